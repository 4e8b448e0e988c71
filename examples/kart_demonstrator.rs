//! How a human-like demonstrator drives each built-in track: for each noise and reaction delay,
//! 20 laps from the start line (seeds 1 to 20) with the falls per lap, how many laps were clean,
//! and how far apart two laps run (the mean distance, in metres, between the karts of laps k
//! and k+1 at the same decision), against pure pursuit's 0.
//! `cargo run --release --example kart_demonstrator -- 0,0.1,0.2,0.3 0,1`
use kart::track::BUILT_IN_TRACKS;
use kart::{drive, Dynamics, HumanLike, Kart, PurePursuit, Track};

fn list<T: std::str::FromStr>(arg: Option<&String>, default: &str) -> Vec<T> {
    arg.map_or(default, String::as_str)
        .split(',')
        .map(|s| s.parse().ok().expect("a list of numbers"))
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let noises: Vec<f64> = list(args.first(), "0,0.1,0.2,0.3");
    let delays: Vec<usize> = list(args.get(1), "0,1");
    let look_ahead: f64 = args.get(2).map_or(10.0, |a| a.parse().expect("metres"));
    let dynamics = Dynamics::default();
    println!("track   noise delay  falls/lap  clean laps  lap-to-lap apart (m)");
    for (name, _) in BUILT_IN_TRACKS {
        let track = Track::named_or_file(name).expect("a built-in track");
        for &delay in &delays {
            for &noise in &noises {
                let human = HumanLike {
                    expert: PurePursuit { look_ahead },
                    noise,
                    delay,
                };
                let laps: Vec<(Kart, Vec<(f64, f64)>)> = (1..=20u64)
                    .map(|seed| {
                        let mut rng = imitation::seed::rng(seed, &[]);
                        let mut history: std::collections::VecDeque<Kart> = Default::default();
                        let mut path = Vec::new();
                        let end = drive(&track, &dynamics, 1, |kart| {
                            path.push((kart.x, kart.y));
                            history.push_front(*kart);
                            history.truncate(delay + 1);
                            let seen = history.back().copied().unwrap_or(*kart);
                            human.steer(&track, &dynamics, &seen, imitation::seed::normal(&mut rng))
                        });
                        (end, path)
                    })
                    .collect();
                let falls: u32 = laps.iter().map(|(k, _)| k.falls).sum();
                let clean = laps.iter().filter(|(k, _)| k.falls == 0).count();
                let apart: f64 = laps
                    .windows(2)
                    .map(|w| {
                        let n = w[0].1.len().min(w[1].1.len());
                        (0..n)
                            .map(|i| {
                                let (a, b) = (w[0].1[i], w[1].1[i]);
                                (a.0 - b.0).hypot(a.1 - b.1)
                            })
                            .sum::<f64>()
                            / n as f64
                    })
                    .sum::<f64>()
                    / (laps.len() - 1) as f64;
                println!(
                    "{name:7} {noise:5.2} {delay:5}  {:9.2}  {clean:7}/20  {apart:10.2}",
                    f64::from(falls) / 20.0
                );
            }
        }
    }
}
