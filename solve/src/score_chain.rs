//! Every score a match can reach, as a Markov chain over points: each score with its successors
//! after a point won and a point lost, long deuces and long tiebreaks folded onto equivalent
//! scores (same server and court side). Given the agent's point-win probability at each score,
//! its match-win follows by sweeps over the chain. The exact values of policies that read the
//! score (`policy_value`, `playing_value`) are built on it.

use crate::oracle::PointWinProbabilities;
use std::collections::HashMap;
use tennis_sim::score::{BestOf, Player, Score};

/// A score as the chain keys it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct ScoreKey {
    points: [u16; 2],
    games: [u8; 2],
    sets: [u8; 2],
    game_server: Player,
    winner: Option<Player>,
}

fn fold(score: &Score) -> Score {
    if score.is_over() {
        return score.clone();
    }
    let mut points = [score.points(Player::Agent), score.points(Player::Opponent)];
    // Two points off each side in a tiebreak keep the server and the court side; one in a game.
    let (floor, step) = if score.in_tiebreak() { (8, 2) } else { (4, 1) };
    while points[0] >= floor && points[1] >= floor {
        points = [points[0] - step, points[1] - step];
    }
    let games = [score.games(Player::Agent), score.games(Player::Opponent)];
    let sets = [score.sets(Player::Agent), score.sets(Player::Opponent)];
    Score::at(score.best_of(), points, games, sets, score.game_server())
}

fn key(score: &Score) -> ScoreKey {
    ScoreKey {
        points: [score.points(Player::Agent), score.points(Player::Opponent)],
        games: [score.games(Player::Agent), score.games(Player::Opponent)],
        sets: [score.sets(Player::Agent), score.sets(Player::Opponent)],
        game_server: score.game_server(),
        winner: score.winner(),
    }
}

struct Link {
    score: Score,
    won: usize,
    lost: usize,
}

/// The scores of a match of `best_of` sets; the first is the start (0-0).
pub struct ScoreChain {
    best_of: BestOf,
    links: Vec<Link>,
    index: HashMap<ScoreKey, usize>,
}

impl ScoreChain {
    pub fn new(best_of: BestOf) -> ScoreChain {
        let mut index: HashMap<ScoreKey, usize> = HashMap::new();
        let mut links: Vec<Link> = Vec::new();
        let mut add = |score: Score, links: &mut Vec<Link>| -> usize {
            *index.entry(key(&score)).or_insert_with(|| {
                links.push(Link { score, won: 0, lost: 0 });
                links.len() - 1
            })
        };
        add(Score::new(best_of), &mut links);
        let mut next = 0;
        while next < links.len() {
            if !links[next].score.is_over() {
                for winner in [Player::Agent, Player::Opponent] {
                    let mut score = links[next].score.clone();
                    score.award_point(winner);
                    let child = add(fold(&score), &mut links);
                    match winner {
                        Player::Agent => links[next].won = child,
                        Player::Opponent => links[next].lost = child,
                    }
                }
            }
            next += 1;
        }
        ScoreChain { best_of, links, index }
    }

    pub fn best_of(&self) -> BestOf {
        self.best_of
    }

    pub fn len(&self) -> usize {
        self.links.len()
    }

    pub fn is_empty(&self) -> bool {
        self.links.is_empty()
    }

    pub fn score(&self, i: usize) -> &Score {
        &self.links[i].score
    }

    /// The chain's index of a score of a match of its length (long deuces and tiebreaks folded);
    /// `None` for a score of another length.
    pub fn index_of(&self, score: &Score) -> Option<usize> {
        if score.best_of() != self.best_of {
            return None;
        }
        self.index.get(&key(&fold(score))).copied()
    }

    /// The scores after a point won and after a point lost from score `i` (`None` where the match
    /// is over).
    pub fn successors(&self, i: usize) -> Option<[usize; 2]> {
        let link = &self.links[i];
        (!link.score.is_over()).then_some([link.won, link.lost])
    }

    /// The scores still being played, by index.
    pub fn playing(&self) -> Vec<usize> {
        (0..self.links.len()).filter(|&i| !self.links[i].score.is_over()).collect()
    }

    /// The score after `points` points in a row won by the agent from the start.
    pub fn after_points_won(&self, points: usize) -> usize {
        (0..points).fold(0, |i, _| self.links[i].won)
    }

    /// The agent's match-win probability from every score, given its point-win probability at
    /// each (`point[i]` for score i; ignored where the match is over).
    pub fn match_wins(&self, point: &[f64]) -> Vec<f64> {
        let mut win: Vec<f64> = (self.links.iter())
            .map(|s| match s.score.winner() {
                Some(Player::Agent) => 1.0,
                Some(Player::Opponent) => 0.0,
                None => 0.5,
            })
            .collect();
        // The chain's only cycles are deuces and long tiebreaks, which end with probability at
        // least that of two points in a row: the sweeps converge geometrically.
        for _ in 0..100_000 {
            let mut change: f64 = 0.0;
            for (i, link) in self.links.iter().enumerate() {
                if link.score.is_over() {
                    continue;
                }
                let value = point[i] * win[link.won] + (1.0 - point[i]) * win[link.lost];
                change = change.max((value - win[i]).abs());
                win[i] = value;
            }
            if change < 1e-15 {
                break;
            }
        }
        win
    }

    /// The agent's point-win probability at every score from its probabilities on serve and on
    /// return (normal and pressure points; 0 where the match is over).
    pub fn point_wins(&self, points: &PointWinProbabilities) -> Vec<f64> {
        (self.links.iter())
            .map(|link| {
                let score = &link.score;
                let pressure = usize::from(score.is_pressure_point());
                match (score.is_over(), score.server()) {
                    (true, _) => 0.0,
                    (false, Player::Agent) => points.serve[pressure],
                    (false, Player::Opponent) => points.ret[pressure],
                }
            })
            .collect()
    }

    /// Each score's stake: the agent's match-win after winning its point less that after losing
    /// it (0 where the match is over), given the match-win from every score (`match_wins`).
    pub fn stakes(&self, win: &[f64]) -> Vec<f64> {
        (self.links.iter())
            .map(|link| if link.score.is_over() { 0.0 } else { win[link.won] - win[link.lost] })
            .collect()
    }
}
