//! `bench kart`: the kart's renders with readback and its feature vectors, a second.

use std::time::Instant;

use anyhow::{anyhow, Result};
use clap::Args;
use serde_json::json;

use crate::results::print_table;

#[derive(Args, Debug)]
pub struct KartBenchArgs {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Frames rendered for each figure, 1 to 100000 (after 10 warm-up frames).
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,
    /// A built-in track (oval, kidney, star) or a track file.
    #[arg(long, default_value = "star")]
    pub track: String,
    /// Feature vectors rendered side by side, each by its own renderer on its own thread, 1 to
    /// 64 (a run's roll-outs render on every worker thread at once).
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub renderers: u32,
    /// Frames rendered in one submission for the batched figures, 1 to 256 (what sharing the
    /// round trip to the device would gain; runs render a frame at a time).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=256))]
    pub batch: u32,
}

pub(super) fn kart_bench(args: &KartBenchArgs) -> Result<()> {
    use ::kart::{render, Dynamics, Kart, PurePursuit, Renderer, Track};
    let track = Track::named_or_file(&args.track)?;
    let (dynamics, expert) = (Dynamics::default(), PurePursuit::default());
    // The expert's states along a lap, so that every frame shows something new.
    let mut kart = Kart::at_start(&track);
    let mut states = Vec::new();
    for _ in 0..args.frames + 10 {
        let u = expert.steer(&track, &dynamics, &kart);
        kart.decide(&track, &dynamics, u);
        states.push(kart);
    }
    let warm_up = |renderer: &mut Renderer| -> Result<()> {
        for s in &states[..10] {
            renderer.render(&track, s, render::FRAME)?;
        }
        Ok(())
    };
    // Frames a second since `start`.
    let rate = |start: Instant| f64::from(args.frames) / start.elapsed().as_secs_f64();
    let mut renderer = Renderer::new(&track)?;
    warm_up(&mut renderer)?;
    let start = Instant::now();
    for s in &states[10..] {
        std::hint::black_box(renderer.render(&track, s, render::FRAME)?);
    }
    let frames = rate(start);
    let batch = args.batch as usize;
    let one_features = |renderer: &mut Renderer, share: &[Kart]| -> Result<()> {
        for s in share {
            std::hint::black_box(renderer.features(&track, s)?);
        }
        Ok(())
    };
    let batched_features = |renderer: &mut Renderer, share: &[Kart]| -> Result<()> {
        for karts in share.chunks(batch) {
            std::hint::black_box(renderer.features_many(&track, karts)?);
        }
        Ok(())
    };
    let start = Instant::now();
    one_features(&mut renderer, &states[10..])?;
    let features = rate(start);
    // Side by side: each renderer draws every n-th state, all at once.
    let n = args.renderers as usize;
    let mut renderers = vec![renderer];
    while renderers.len() < n {
        let mut r = Renderer::new(&track)?;
        warm_up(&mut r)?;
        renderers.push(r);
    }
    let shares: Vec<Vec<Kart>> = (0..n)
        .map(|k| states[10..].iter().skip(k).step_by(n).copied().collect())
        .collect();
    let side_by_side_rate = |renderers: &mut Vec<Renderer>,
                             each: &(dyn Fn(&mut Renderer, &[Kart]) -> Result<()> + Sync)|
     -> Result<f64> {
        let start = Instant::now();
        std::thread::scope(|scope| -> Result<()> {
            let handles: Vec<_> = renderers
                .iter_mut()
                .zip(&shares)
                .map(|(r, share)| scope.spawn(|| each(r, share)))
                .collect();
            for h in handles {
                h.join()
                    .map_err(|_| anyhow!("a renderer's thread panicked"))??;
            }
            Ok(())
        })?;
        Ok(rate(start))
    };
    let side_by_side = side_by_side_rate(&mut renderers, &one_features)?;
    let start = Instant::now();
    batched_features(&mut renderers[0], &states[10..])?;
    let batched = rate(start);
    let batched_side_by_side = side_by_side_rate(&mut renderers, &batched_features)?;
    let adapter = renderers[0].adapter.clone();
    if args.json {
        println!(
            "{}",
            json!({"render_800x600_fps": frames, "features_fps": features,
                   "renderers": n, "features_fps_side_by_side": side_by_side,
                   "batch": batch, "features_fps_batched": batched,
                   "features_fps_batched_side_by_side": batched_side_by_side,
                   "adapter": adapter})
        );
    } else {
        print_table(
            &[
                "adapter",
                "800x600 frames/s",
                "feature vectors/s",
                &format!("feature vectors/s, {n} renderers"),
                &format!("{batch} a submission"),
                &format!("{n} renderers, {batch} a submission"),
            ],
            &[vec![
                adapter,
                format!("{frames:.0}"),
                format!("{features:.0}"),
                format!("{side_by_side:.0}"),
                format!("{batched:.0}"),
                format!("{batched_side_by_side:.0}"),
            ]],
        );
    }
    Ok(())
}
