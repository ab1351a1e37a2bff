//! The learner's side of the league (self-play, and the opponent checkpoints a run trains
//! against): the checkpoints' networks as its first members, and when the online network is due
//! to join it (once each time the updates pass a multiple of the sparring's `league_every`).
//! Where the members go is the mode's: the local actor's league, or `LeagueServer` over Zenoh.

use crate::config::TrainConfig;
use anyhow::Context;
use tennis_dqn::{checkpoint, QNetwork};

pub struct League {
    /// A new member every this many updates (self-play only).
    every: Option<u64>,
    /// Members taken so far from the online network.
    taken: u64,
    /// The configuration's opponent checkpoints' networks: the first members.
    opponents: Vec<QNetwork>,
}

impl League {
    /// The league of `config`, its opponent checkpoints loaded (before anything is written).
    pub fn new(config: &TrainConfig) -> anyhow::Result<League> {
        let opponents = (config.opponent_checkpoints.iter())
            .map(|path| {
                checkpoint::load_playing_network(path)
                    .with_context(|| format!("opponent checkpoint {}", path.display()))
            })
            .collect::<anyhow::Result<_>>()?;
        let every =
            config.sparring.as_ref().filter(|s| s.league_share > 0.0).map(|s| s.league_every);
        Ok(League { every, taken: 0, opponents })
    }

    /// The league is not in checkpoints: a resumed run's starts again from its next member.
    pub fn resumed(&mut self, updates: u64) {
        self.taken = self.every.map_or(0, |every| updates / every);
    }

    /// Whether the online network is to join the league now, `updates` made: once each time they
    /// pass a multiple of `league_every` (never outside self-play).
    pub fn member_due(&mut self, updates: u64) -> bool {
        let Some(every) = self.every else { return false };
        let members = updates / every;
        let due = members > self.taken;
        self.taken = members;
        due
    }

    /// The opponent checkpoints' networks: the league's first members.
    pub fn opponents(&self) -> &[QNetwork] {
        &self.opponents
    }
}

/// A member's own copy of `network` (the league keeps it while the network trains on).
pub fn member_copy(network: &QNetwork) -> QNetwork {
    let mut member = QNetwork::zeros(network.shape(), network.device());
    member.copy_from(network);
    member
}

#[cfg(test)]
mod tests {
    use super::*;
    use tennis_protocol::Sparring;

    fn league_of(share: f64, every: u64) -> League {
        let sparring =
            Sparring { league_share: share, league_every: every, ..Sparring::styles(vec![]) };
        League::new(&TrainConfig { sparring: Some(sparring), ..TrainConfig::default() }).unwrap()
    }

    #[test]
    fn the_online_network_joins_once_each_time_the_updates_pass_a_multiple() {
        let mut league = league_of(0.5, 10);
        let due: Vec<u64> = (0..=35).filter(|&updates| league.member_due(updates)).collect();
        assert_eq!(due, [10, 20, 30]);
        // Updates taken several at a time still give one member per multiple passed.
        assert!(league.member_due(52) && !league.member_due(55) && league.member_due(60));
    }

    #[test]
    fn a_resumed_league_waits_for_its_next_multiple_and_no_share_means_no_members() {
        let mut league = league_of(0.5, 10);
        league.resumed(47);
        assert!(!league.member_due(49));
        assert!(league.member_due(50));
        let mut styles_only = league_of(0.0, 10);
        assert!((0..100).all(|updates| !styles_only.member_due(updates)));
    }
}
