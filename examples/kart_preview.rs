//! A first look at the kart experiment (the full one is `dagger-lab kart`):
//! supervised vs DAgger with ridge regression on the 1,425 LAB features, one lap of data an
//! iteration, falls per lap of each iteration's policy.
//! `cargo run --release --example kart_preview -- tracks/star.txt 8`
use imitation::{Algorithm, Budget, TrainConfig};
use kart::{KartEnv, PurePursuit, Track};
use learners::Ridge;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let track = Track::load(std::path::Path::new(
        args.first().map_or("tracks/star.txt", String::as_str),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let iterations: u32 = args.get(1).map_or(8, |a| a.parse().expect("iterations"));
    let name = track.name.clone();
    let task = KartEnv::new(track, 1).unwrap_or_else(|e| panic!("{e}"));
    let config = TrainConfig {
        iterations,
        budget: Budget::Episodes(1),
        validation: Budget::Episodes(1),
        test: Budget::Episodes(1),
        diagnostics: Budget::Episodes(0),
        seed: 1,
        eval_seed: None,
        mixture: Default::default(),
        update: imitation::Update::Refit,
    };
    for algo in ["sup", "dagger", "smile:0.1"] {
        let algorithm: Algorithm = algo.parse().expect("a known name");
        let trained = imitation::train(
            &task,
            &PurePursuit::default(),
            &Ridge::default(),
            &algorithm,
            &config,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let falls: Vec<String> = trained
            .records
            .iter()
            .map(|r| format!("{:.1}", r.test.mean))
            .collect();
        println!(
            "{name} {algo:>10}: falls per lap by iteration {}",
            falls.join(" ")
        );
    }
}
