use std::time::Instant;
use tennis_sim::BestOf;
use tennis_solve::{solve, GameSpec, Rounding};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spacing: f64 = args[1].parse().unwrap();
    let best_of = if args[2] == "1" { BestOf::One } else { BestOf::Three };
    let skill: f64 = args[3].parse().unwrap();
    let spec = GameSpec::paper(skill, best_of, spacing);
    for rounding in [Rounding::Down, Rounding::Up, Rounding::Interpolate] {
        let t = Instant::now();
        let s = solve(&spec, rounding, |_| false);
        println!("{rounding:?} {:.6} in {:.1}s breach {:?} point solves {} scores {}", 100.0 * s.match_win(), t.elapsed().as_secs_f64(), s.monotone_breach, s.point_solves, s.chain.len());
    }
}
