//! Tennis scoring: points with deuce and advantage, games, sets to six with a tiebreak at 6-6,
//! the service rotation (also inside a tiebreak) and the court side.

use crate::rules::{GAME_POINTS, PRESSURE_POINTS, SET_GAMES, TIEBREAK_POINTS, WIN_MARGIN};
use serde::{Deserialize, Serialize};

/// Whether the point after `points_played` points of a game or tiebreak is served by the other
/// player than the one who served its first point: in a tiebreak the serve passes after the first
/// point and then every two; in a game never.
pub(crate) fn serve_passed_on(tiebreak: bool, points_played: u16) -> bool {
    tiebreak && points_played.div_ceil(2) % 2 == 1
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Player {
    Agent,
    Opponent,
}

impl Player {
    pub const fn other(self) -> Player {
        match self {
            Player::Agent => Player::Opponent,
            Player::Opponent => Player::Agent,
        }
    }

    pub const fn index(self) -> usize {
        self as usize
    }
}

/// Best of one or of three sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BestOf {
    #[serde(rename = "1")]
    One,
    #[serde(rename = "3")]
    Three,
}

impl BestOf {
    pub const fn sets_to_win(self) -> u8 {
        match self {
            BestOf::One => 1,
            BestOf::Three => 2,
        }
    }

    pub const fn max_sets(self) -> usize {
        2 * self.sets_to_win() as usize - 1
    }
}

/// What a point did to the score beyond the point itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointEffect {
    /// The game (or tiebreak) goes on.
    None,
    /// Someone won the game; the set goes on.
    Game(Player),
    /// Someone won the game and with it the set; the match goes on.
    Set(Player),
    /// Someone won the match.
    Match(Player),
}

/// The whole score of a match. Counts are indexed by `Player::index`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Score {
    best_of: BestOf,
    /// Real point counts of the current game or tiebreak (not capped at the display value).
    points: [u16; 2],
    /// Games in the current set.
    games: [u8; 2],
    sets: [u8; 2],
    /// Games of each finished set, agent first.
    finished_sets: Vec<[u8; 2]>,
    tiebreak: bool,
    /// Who serves this game, or in a tiebreak who served its first point.
    game_server: Player,
    winner: Option<Player>,
}

impl Score {
    /// A new match; the agent serves the first game.
    pub fn new(best_of: BestOf) -> Score {
        Score {
            best_of,
            points: [0; 2],
            games: [0; 2],
            sets: [0; 2],
            finished_sets: Vec::with_capacity(best_of.max_sets()),
            tiebreak: false,
            game_server: Player::Agent,
            winner: None,
        }
    }

    /// A score in the middle of a match: `points`, `games` and `sets` agent first (6-6 games is a
    /// tiebreak), `game_server` serving the current game or the tiebreak's first point. The games
    /// of sets already finished are not known and are not recorded.
    pub fn at(
        best_of: BestOf,
        points: [u16; 2],
        games: [u8; 2],
        sets: [u8; 2],
        game_server: Player,
    ) -> Score {
        Score {
            points,
            games,
            sets,
            tiebreak: games == [SET_GAMES; 2],
            game_server,
            ..Score::new(best_of)
        }
    }

    pub fn best_of(&self) -> BestOf {
        self.best_of
    }

    pub fn points(&self, player: Player) -> u16 {
        self.points[player.index()]
    }

    pub fn games(&self, player: Player) -> u8 {
        self.games[player.index()]
    }

    pub fn sets(&self, player: Player) -> u8 {
        self.sets[player.index()]
    }

    pub fn finished_sets(&self) -> &[[u8; 2]] {
        &self.finished_sets
    }

    /// Who serves this game, or in a tiebreak who served its first point.
    pub fn game_server(&self) -> Player {
        self.game_server
    }

    pub fn in_tiebreak(&self) -> bool {
        self.tiebreak
    }

    pub fn winner(&self) -> Option<Player> {
        self.winner
    }

    pub fn is_over(&self) -> bool {
        self.winner.is_some()
    }

    /// Points already played in the current game or tiebreak.
    pub fn points_played(&self) -> u16 {
        self.points[0] + self.points[1]
    }

    /// The server of the next point. In a tiebreak the player due to serve serves point 1, then
    /// service alternates every two points.
    pub fn server(&self) -> Player {
        if serve_passed_on(self.tiebreak, self.points_played()) {
            self.game_server.other()
        } else {
            self.game_server
        }
    }

    /// Both players have at least three points in the current game or tiebreak.
    pub fn is_pressure_point(&self) -> bool {
        self.points[0] >= PRESSURE_POINTS && self.points[1] >= PRESSURE_POINTS
    }

    /// Court side of the next point: deuce side after an even number of points, ad side after odd.
    pub fn is_ad_court(&self) -> bool {
        self.points_played() % 2 == 1
    }

    /// Point counts as the observation shows them: deuce is 3-3 and advantage 4-3 in a normal
    /// game; a tiebreak shows its raw counts.
    pub fn display_points(&self) -> [u16; 2] {
        let [a, b] = self.points;
        if self.tiebreak || !self.is_pressure_point() {
            return [a, b];
        }
        match a.cmp(&b) {
            std::cmp::Ordering::Equal => [PRESSURE_POINTS; 2],
            std::cmp::Ordering::Greater => [PRESSURE_POINTS + 1, PRESSURE_POINTS],
            std::cmp::Ordering::Less => [PRESSURE_POINTS, PRESSURE_POINTS + 1],
        }
    }

    /// Deuce, agent advantage, opponent advantage (normal games only).
    pub fn deuce_flags(&self) -> [bool; 3] {
        if self.tiebreak || !self.is_pressure_point() {
            return [false; 3];
        }
        let [a, b] = self.points;
        [a == b, a == b + 1, b == a + 1]
    }

    /// Records the winner of a point and advances games, sets and the match as the rules say.
    pub fn award_point(&mut self, winner: Player) -> PointEffect {
        debug_assert!(!self.is_over(), "a point was awarded after the match ended");
        let w = winner.index();
        self.points[w] += 1;
        let target = if self.tiebreak { TIEBREAK_POINTS } else { GAME_POINTS };
        let lead = self.points[w].saturating_sub(self.points[1 - w]);
        if self.points[w] < target || lead < WIN_MARGIN {
            return PointEffect::None;
        }
        self.award_game(winner)
    }

    fn award_game(&mut self, winner: Player) -> PointEffect {
        let w = winner.index();
        let tiebreak_won = self.tiebreak;
        self.points = [0; 2];
        self.tiebreak = false;
        // Service alternates every game; a tiebreak counts as a game served by the player who
        // served its first point, so its receiver serves the next set's first game.
        self.game_server = self.game_server.other();
        self.games[w] += 1;
        let lead = self.games[w].saturating_sub(self.games[1 - w]);
        let set_won = tiebreak_won || (self.games[w] >= SET_GAMES && u16::from(lead) >= WIN_MARGIN);
        if !set_won {
            if self.games == [SET_GAMES; 2] {
                self.tiebreak = true;
            }
            return PointEffect::Game(winner);
        }
        self.finished_sets.push(self.games);
        self.games = [0; 2];
        self.sets[w] += 1;
        if self.sets[w] == self.best_of.sets_to_win() {
            self.winner = Some(winner);
            return PointEffect::Match(winner);
        }
        PointEffect::Set(winner)
    }

    /// Who is ahead, comparing sets, then games of the current set, then points of the current
    /// game; `None` when level on all three. Used to decide a truncated match.
    pub fn leader(&self) -> Option<Player> {
        let key = |p: usize| (self.sets[p], self.games[p], self.points[p]);
        match key(0).cmp(&key(1)) {
            std::cmp::Ordering::Greater => Some(Player::Agent),
            std::cmp::Ordering::Less => Some(Player::Opponent),
            std::cmp::Ordering::Equal => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Player::{Agent, Opponent};

    fn play(score: &mut Score, winners: &[Player]) -> PointEffect {
        let mut effect = PointEffect::None;
        for &w in winners {
            effect = score.award_point(w);
        }
        effect
    }

    fn win_game(score: &mut Score, player: Player) -> PointEffect {
        play(score, &[player; 4])
    }

    #[test]
    fn love_game_and_serve_alternation() {
        let mut score = Score::new(BestOf::Three);
        assert_eq!(score.server(), Agent);
        assert_eq!(play(&mut score, &[Agent; 3]), PointEffect::None);
        assert_eq!(score.points(Agent), 3);
        assert_eq!(score.award_point(Agent), PointEffect::Game(Agent));
        assert_eq!((score.points(Agent), score.points(Opponent)), (0, 0));
        assert_eq!(score.games(Agent), 1);
        assert_eq!(score.server(), Opponent);
        win_game(&mut score, Opponent);
        assert_eq!(score.server(), Agent);
    }

    #[test]
    fn deuce_advantage_and_display() {
        let mut score = Score::new(BestOf::Three);
        play(&mut score, &[Agent, Opponent, Agent, Opponent, Agent, Opponent]);
        assert!(score.is_pressure_point());
        assert_eq!(score.display_points(), [3, 3]);
        assert_eq!(score.deuce_flags(), [true, false, false]);
        score.award_point(Agent);
        assert_eq!(score.display_points(), [4, 3]);
        assert_eq!(score.deuce_flags(), [false, true, false]);
        score.award_point(Opponent); // back to deuce
        score.award_point(Opponent);
        assert_eq!(score.display_points(), [3, 4]);
        assert_eq!(score.deuce_flags(), [false, false, true]);
        assert_eq!((score.points(Agent), score.points(Opponent)), (4, 5));
        assert_eq!(score.award_point(Opponent), PointEffect::Game(Opponent));
        assert_eq!(score.games(Opponent), 1);
        // 3-2 is neither pressure nor deuce.
        let mut score = Score::new(BestOf::Three);
        play(&mut score, &[Agent, Agent, Agent, Opponent, Opponent]);
        assert!(!score.is_pressure_point());
        assert_eq!(score.display_points(), [3, 2]);
        assert_eq!(score.deuce_flags(), [false; 3]);
    }

    #[test]
    fn court_side_follows_real_point_count() {
        let mut score = Score::new(BestOf::Three);
        assert!(!score.is_ad_court());
        let mut expected_ad = false;
        for winner in [Agent, Opponent, Agent, Opponent, Agent, Opponent, Agent, Opponent] {
            score.award_point(winner);
            expected_ad = !expected_ad;
            assert_eq!(score.is_ad_court(), expected_ad, "after {} points", score.points_played());
        }
        // Eight points played (deuce for the fourth time): deuce side although display says 3-3.
        assert!(!score.is_ad_court());
        score.award_point(Agent);
        assert!(score.is_ad_court());
    }

    #[test]
    fn set_needs_two_games_margin_and_seven_five_wins() {
        let mut score = Score::new(BestOf::Three);
        for _ in 0..5 {
            win_game(&mut score, Agent);
            win_game(&mut score, Opponent);
        }
        assert_eq!((score.games(Agent), score.games(Opponent)), (5, 5));
        assert_eq!(win_game(&mut score, Agent), PointEffect::Game(Agent)); // 6-5: not yet
        assert_eq!(win_game(&mut score, Agent), PointEffect::Set(Agent)); // 7-5
        assert_eq!(score.finished_sets(), &[[7, 5]]);
        assert_eq!((score.games(Agent), score.games(Opponent)), (0, 0));
        assert_eq!(score.sets(Agent), 1);
    }

    #[test]
    fn six_love_set_and_best_of_three_match() {
        let mut score = Score::new(BestOf::Three);
        for _ in 0..5 {
            assert_eq!(win_game(&mut score, Agent), PointEffect::Game(Agent));
        }
        assert_eq!(win_game(&mut score, Agent), PointEffect::Set(Agent));
        for _ in 0..6 {
            win_game(&mut score, Opponent);
        }
        assert_eq!((score.sets(Agent), score.sets(Opponent)), (1, 1));
        for _ in 0..5 {
            win_game(&mut score, Opponent);
        }
        assert_eq!(win_game(&mut score, Opponent), PointEffect::Match(Opponent));
        assert!(score.is_over());
        assert_eq!(score.winner(), Some(Opponent));
        assert_eq!(score.finished_sets(), &[[6, 0], [0, 6], [0, 6]]);
    }

    #[test]
    fn best_of_one_ends_after_one_set() {
        let mut score = Score::new(BestOf::One);
        for _ in 0..5 {
            win_game(&mut score, Agent);
        }
        assert_eq!(win_game(&mut score, Agent), PointEffect::Match(Agent));
        assert_eq!(score.winner(), Some(Agent));
    }

    fn reach_six_all(score: &mut Score) {
        for _ in 0..6 {
            win_game(score, Agent);
            win_game(score, Opponent);
        }
    }

    #[test]
    fn tiebreak_at_six_all_with_its_service_rotation() {
        let mut score = Score::new(BestOf::Three);
        reach_six_all(&mut score);
        assert!(score.in_tiebreak());
        // Twelve games played, agent served game 1, so the agent is due to serve: points 1, then
        // opponent 2-3, agent 4-5, opponent 6-7, ...
        let expected = [Agent, Opponent, Opponent, Agent, Agent, Opponent, Opponent, Agent, Agent];
        for (k, &server) in expected.iter().enumerate() {
            assert_eq!(score.server(), server, "tiebreak point {}", k + 1);
            assert_eq!(score.is_ad_court(), k % 2 == 1);
            // Alternate winners so the tiebreak goes on (4-4 after eight points).
            score.award_point(if k % 2 == 0 { Agent } else { Opponent });
        }
        assert_eq!(score.display_points(), [5, 4], "tiebreaks show raw counts");
        assert_eq!(score.deuce_flags(), [false; 3]);
        assert!(score.is_pressure_point());
    }

    #[test]
    fn tiebreak_to_seven_by_two_then_points_reset_and_receiver_serves_next_set() {
        let mut score = Score::new(BestOf::Three);
        reach_six_all(&mut score);
        let tiebreak_first_server = score.server();
        // 6-6 in the tiebreak, then 7-6, 7-7, 8-7, 9-7.
        for _ in 0..6 {
            score.award_point(Agent);
            score.award_point(Opponent);
        }
        assert_eq!(score.award_point(Agent), PointEffect::None); // 7-6
        assert_eq!(score.award_point(Opponent), PointEffect::None); // 7-7
        assert_eq!(score.award_point(Agent), PointEffect::None); // 8-7
        assert_eq!(score.award_point(Agent), PointEffect::Set(Agent)); // 9-7
        assert_eq!(score.finished_sets(), &[[7, 6]]);
        assert!(!score.in_tiebreak());
        assert_eq!((score.points(Agent), score.points(Opponent)), (0, 0));
        assert_eq!(score.server(), tiebreak_first_server.other());
    }

    #[test]
    fn seven_nil_tiebreak_wins() {
        let mut score = Score::new(BestOf::One);
        reach_six_all(&mut score);
        assert_eq!(play(&mut score, &[Opponent; 6]), PointEffect::None);
        assert_eq!(score.award_point(Opponent), PointEffect::Match(Opponent));
        assert_eq!(score.finished_sets(), &[[6, 7]]);
    }

    #[test]
    fn leader_compares_sets_then_games_then_points() {
        let mut score = Score::new(BestOf::Three);
        assert_eq!(score.leader(), None);
        score.award_point(Opponent);
        assert_eq!(score.leader(), Some(Opponent));
        win_game(&mut score, Agent); // the agent wins the game from 0-15
        assert_eq!(score.leader(), Some(Agent));
        score.award_point(Opponent);
        score.award_point(Opponent);
        assert_eq!(score.leader(), Some(Agent), "games outrank points");
        let mut score = Score::new(BestOf::Three);
        for _ in 0..6 {
            win_game(&mut score, Opponent);
        }
        assert_eq!(score.sets(Opponent), 1);
        for _ in 0..5 {
            win_game(&mut score, Agent);
        }
        assert_eq!(score.leader(), Some(Opponent), "sets outrank games");
    }
}
