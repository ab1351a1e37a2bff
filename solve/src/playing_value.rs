//! The exact standing of a policy that reads observations, in the playing mode (fatigue-free):
//! the policy is asked once in each of its nodes of the point game at every score a match can
//! reach (`ScoreChain`; a score's nodes are those of its server and its pressure), so it may play
//! differently by the score, as in a match. Each distinct table of choices is solved against an
//! opponent (a style's table, or its best response, which minimises the point at every score and
//! so the match), and the match-win follows by the chain. `point_game::Standing::of` is the same
//! for a policy asked at one score per point state.

use crate::point_game::{table_side, PointGame, PointNode, Side, Standing};
use crate::policy_value::{check_choices, ObservationPolicy, PolicyValueError};
use crate::score_chain::ScoreChain;
use std::collections::HashMap;
use tennis_sim::action::{Action, Phase};
use tennis_sim::observation::Observation;
use tennis_sim::score::{BestOf, Player};

/// A policy's choices at every score of a match of `best_of` sets, asked once; valued at any
/// skill and against any opponent afterwards (the observation shows neither).
pub struct PlayingTable {
    chain: ScoreChain,
    /// The distinct tables of choices (one action per node of `PointNode::agent_nodes()`)...
    tables: Vec<Vec<Action>>,
    /// ...and the one each score plays (unused where the match is over).
    table_of: Vec<usize>,
}

/// What the policy is asked, in order: each score still played with its nodes.
struct Questions {
    chain: ScoreChain,
    asked: Vec<(usize, usize)>,
    observations: Vec<Observation>,
}

fn questions(best_of: BestOf, fatigue: f32) -> Questions {
    let chain = ScoreChain::new(best_of);
    let nodes = PointNode::agent_nodes();
    let mut asked = Vec::new();
    let mut observations = Vec::new();
    for i in chain.playing() {
        let score = chain.score(i);
        for (k, node) in nodes.iter().enumerate() {
            if node.server == score.server() && node.pressure == score.is_pressure_point() {
                asked.push((i, k));
                observations.push(node.observation_at(score, fatigue));
            }
        }
    }
    Questions { chain, asked, observations }
}

impl PlayingTable {
    /// Every observation the table asks a policy, in the order `from_choices` reads the answers:
    /// both fatigues shown at `fatigue`.
    pub fn observations(best_of: BestOf, fatigue: f32) -> Vec<Observation> {
        questions(best_of, fatigue).observations
    }

    /// The table from a policy's answers to `observations(best_of, _)`.
    pub fn from_choices(
        best_of: BestOf,
        choices: &[Action],
    ) -> Result<PlayingTable, PolicyValueError> {
        let Questions { chain, asked, .. } = questions(best_of, 0.0);
        let nodes = PointNode::agent_nodes();
        let phases: Vec<Phase> = asked.iter().map(|&(_, k)| nodes[k].phase()).collect();
        check_choices(choices, &phases)?;
        // Nodes of another server or pressure are never reached from a score's point: any valid
        // action stands there.
        let unreached: Vec<Action> = nodes.iter().map(|n| n.phase().actions()[0]).collect();
        let mut per_score: Vec<Option<Vec<Action>>> = vec![None; chain.len()];
        for (&(i, k), &action) in asked.iter().zip(choices) {
            per_score[i].get_or_insert_with(|| unreached.clone())[k] = action;
        }
        let mut index: HashMap<Vec<Action>, usize> = HashMap::new();
        let mut tables = Vec::new();
        let table_of = per_score
            .into_iter()
            .map(|table| {
                let Some(table) = table else { return 0 };
                *index.entry(table.clone()).or_insert_with(|| {
                    tables.push(table);
                    tables.len() - 1
                })
            })
            .collect();
        Ok(PlayingTable { chain, tables, table_of })
    }

    /// Asks `policy` at every score (both fatigues shown at `fatigue`).
    pub fn build(
        policy: &mut dyn ObservationPolicy,
        best_of: BestOf,
        fatigue: f32,
    ) -> Result<PlayingTable, PolicyValueError> {
        let choices = policy.choose(&PlayingTable::observations(best_of, fatigue));
        PlayingTable::from_choices(best_of, &choices)
    }

    /// How many different tables the policy plays across the scores (1: it ignores the score).
    pub fn distinct_tables(&self) -> usize {
        self.tables.len()
    }

    /// The policy's exact match-win at `skill` against `opponent`.
    pub fn match_win(&self, skill: f64, opponent: Side<'_>) -> f64 {
        let sides: Vec<_> = (self.tables.iter())
            .map(|table| table_side(table).expect("choices checked against their phases"))
            .collect();
        let mut solved: HashMap<(usize, Player, bool), f64> = HashMap::new();
        let point: Vec<f64> = (0..self.chain.len())
            .map(|i| {
                let score = self.chain.score(i);
                if score.is_over() {
                    return 0.0;
                }
                let (table, server, pressure) =
                    (self.table_of[i], score.server(), score.is_pressure_point());
                *solved.entry((table, server, pressure)).or_insert_with(|| {
                    PointGame::point_win(
                        skill,
                        Side::Fixed(&sides[table]),
                        opponent,
                        server,
                        pressure,
                    )
                })
            })
            .collect();
        self.chain.match_wins(&point)[0]
    }

    /// The policy's exact standing at `skill`: against its best response and each style.
    pub fn standing(&self, skill: f64) -> Standing {
        Standing::from_match_wins(skill, self.chain.best_of(), &|opponent| {
            self.match_win(skill, opponent)
        })
    }
}
