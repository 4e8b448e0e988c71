//! The renderer against a stored reference frame, and the features' shape. These tests need a
//! graphics adapter (Mesa's llvmpipe is enough) and fail, saying what to install, without one.

use std::path::Path;

use kart::{render, Dynamics, Kart, PurePursuit, Renderer, Track};

fn oval() -> Track {
    Track::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tracks/oval.txt")).unwrap()
}

/// The expert's kart `decisions` steering decisions into a lap.
fn kart_after(track: &Track, decisions: usize) -> Kart {
    let (dynamics, expert) = (Dynamics::default(), PurePursuit::default());
    let mut kart = Kart::at_start(track);
    for _ in 0..decisions {
        let u = expert.steer(track, &dynamics, &kart);
        kart.decide(track, &dynamics, u);
    }
    kart
}

fn renderer(track: &Track) -> Renderer {
    Renderer::new(track).unwrap_or_else(|e| panic!("{e}"))
}

fn read_png(path: &Path) -> (Vec<u8>, u32, u32) {
    let image = image::open(path).unwrap().to_rgba8();
    let (w, h) = image.dimensions();
    (image.into_raw(), w, h)
}

#[test]
fn a_frame_matches_the_stored_reference() {
    let track = oval();
    let kart = kart_after(&track, 15);
    let mut r = renderer(&track);
    let pixels = r.render(&track, &kart, render::FRAME).unwrap();
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/oval-3s.png");
    if std::env::var_os("KART_WRITE_REFERENCE").is_some() {
        let (w, h) = render::FRAME;
        image::save_buffer(&reference, &pixels, w, h, image::ColorType::Rgba8).unwrap();
    }
    let (want, w, h) = read_png(&reference);
    assert_eq!((w, h), render::FRAME);
    assert_eq!(want.len(), pixels.len());
    // Rasterisers may differ on edge pixels: most pixels must match closely, and on average.
    let diffs: Vec<u32> = pixels
        .iter()
        .zip(&want)
        .map(|(a, b)| u32::from(a.abs_diff(*b)))
        .collect();
    let mean = diffs.iter().sum::<u32>() as f64 / diffs.len() as f64;
    let close = diffs
        .chunks(4)
        .filter(|px| px.iter().all(|&d| d <= 24))
        .count() as f64
        / (diffs.len() / 4) as f64;
    assert!(
        mean < 2.0 && close > 0.98,
        "adapter {}: mean difference {mean}, {close} of pixels close",
        r.adapter
    );
}

#[test]
fn the_view_shows_road_below_and_space_above() {
    let track = oval();
    let kart = kart_after(&track, 5);
    let mut r = renderer(&track);
    let (w, h) = render::FRAME;
    let pixels = r.render(&track, &kart, render::FRAME).unwrap();
    let at = |x: u32, y: u32| {
        let p = ((y * w + x) * 4) as usize;
        [pixels[p], pixels[p + 1], pixels[p + 2]]
    };
    let road = track.colours.road;
    let bottom = at(w / 2, h - 5);
    assert!(
        bottom.iter().zip(&road).all(|(a, b)| a.abs_diff(*b) <= 8),
        "road under the camera: {bottom:?}"
    );
    let space = track.colours.space;
    let space_pixels = (0..w).filter(|&x| at(x, 5) == space).count();
    assert!(space_pixels > w as usize / 2, "space above the horizon");
}

#[test]
fn features_are_1425_lab_numbers_and_follow_the_view() {
    let track = oval();
    let mut r = renderer(&track);
    let start = r.features(&track, &Kart::at_start(&track)).unwrap();
    assert_eq!(start.len(), render::FEATURES);
    assert_eq!(start.len(), 1_425);
    for cell in start.chunks(3) {
        assert!(
            (0.0..=100.0).contains(&cell[0]) && cell[1].abs() < 130.0 && cell[2].abs() < 130.0,
            "{cell:?}"
        );
    }
    assert_eq!(
        start,
        r.features(&track, &Kart::at_start(&track)).unwrap(),
        "the same state, the same features"
    );
    let later = r.features(&track, &kart_after(&track, 20)).unwrap();
    assert_ne!(start, later, "another place, another view");
    // The bottom row of cells is road: grey, so a and b near zero.
    let bottom = &start[18 * 25 * 3..];
    assert!(
        bottom
            .chunks(3)
            .take(25)
            .filter(|c| c[1].abs() < 5.0 && c[2].abs() < 10.0)
            .count()
            > 15
    );
}

#[test]
fn frames_rendered_in_one_submission_equal_frames_rendered_one_by_one() {
    let track = oval();
    let karts: Vec<Kart> = (0..11).map(|k| kart_after(&track, 9 * k)).collect();
    let mut r = renderer(&track);
    let one_by_one: Vec<Vec<f32>> = karts
        .iter()
        .map(|k| r.features(&track, k).unwrap())
        .collect();
    // Batches of different sizes, so that slots are reused and grown.
    let mut together = r.features_many(&track, &karts[..4]).unwrap();
    together.extend(r.features_many(&track, &karts[4..]).unwrap());
    assert_eq!(together, one_by_one);
    assert_eq!(
        r.features_many(&track, &karts[2..3]).unwrap()[0],
        one_by_one[2]
    );
    assert!(r.features_many(&track, &[]).unwrap().is_empty());
}

#[test]
fn frames_rendered_side_by_side_by_several_renderers_equal_one_renderers() {
    use imitation::{Env, Features};
    let track = oval();
    let karts: Vec<Kart> = (0..24).map(|k| kart_after(&track, 7 * k)).collect();
    let mut one = renderer(&track);
    let alone: Vec<Vec<f32>> = karts
        .iter()
        .map(|k| one.features(&track, k).unwrap())
        .collect();
    // Three threads asking the env for frames at once: it opens renderers beside its first.
    let env = kart::KartEnv::new(track.clone(), 1).unwrap_or_else(|e| panic!("{e}"));
    let together = std::sync::Barrier::new(3);
    let side_by_side: Vec<Vec<f32>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..3)
            .map(|t| {
                let (env, karts, together) = (&env, &karts, &together);
                scope.spawn(move || {
                    together.wait();
                    (t..karts.len())
                        .step_by(3)
                        .map(|i| {
                            let mut state = env.reset(&imitation::EpisodeSpec {
                                split: imitation::Split::Train,
                                iteration: 1,
                                index: 0,
                                seed: 1,
                            });
                            state.kart = karts[i];
                            let mut features = Features::Dense(vec![0.0; render::FEATURES]);
                            env.observe(&state, &mut features);
                            let Features::Dense(values) = features else {
                                unreachable!()
                            };
                            (i, values)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<(usize, Vec<f32>)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect();
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, v)| v).collect()
    });
    assert_eq!(side_by_side, alone);
    assert!(
        env.renderers_opened() >= 2,
        "the threads rendered one at a time"
    );
}

#[test]
fn averaging_to_the_grid_is_exact_on_flat_colour() {
    let (w, h) = render::FEATURE_FRAME;
    let pixels: Vec<u8> = (0..w * h).flat_map(|_| [255u8, 0, 0, 255]).collect();
    let lab = render::average_to_lab(&pixels, w, h);
    assert_eq!(lab.len(), 1_425);
    assert!(lab
        .chunks(3)
        .all(|c| (c[0] - 53.24).abs() < 0.05 && (c[1] - 80.09).abs() < 0.05));
}

#[test]
fn each_cell_is_the_rounded_mean_of_its_whole_block_and_the_rows_past_the_last_block_are_left_out()
{
    // The paper's 800 x 600 view, where 19 blocks of 31 rows leave 11 rows out (the lab's own
    // feature frame, 100 x 76, divides evenly).
    let (w, h) = (800, 600);
    let (bw, bh) = (w / 25, h / 19);
    // A frame of varied colours, with the rows past the last whole block white, so averaging
    // them in would show.
    let pixel = |x: u32, y: u32| -> [u8; 4] {
        if y >= 19 * bh {
            return [255; 4];
        }
        let v = x
            .wrapping_mul(2_654_435_761)
            .wrapping_add(y.wrapping_mul(40_503));
        [(v >> 3) as u8, (v >> 11) as u8, (v >> 19) as u8, 255]
    };
    let pixels: Vec<u8> = (0..h)
        .flat_map(|y| (0..w).flat_map(move |x| pixel(x, y)))
        .collect();
    let lab = render::average_to_lab(&pixels, w, h);
    for (cell, got) in lab.chunks(3).enumerate() {
        let (gx, gy) = (cell as u32 % 25, cell as u32 / 25);
        let mut sum = [0u32; 3];
        for y in gy * bh..(gy + 1) * bh {
            for x in gx * bw..(gx + 1) * bw {
                let p = pixel(x, y);
                for c in 0..3 {
                    sum[c] += u32::from(p[c]);
                }
            }
        }
        let n = bw * bh;
        let mean = sum.map(|s| ((s + n / 2) / n) as u8);
        assert_eq!(got, kart::cielab::srgb8_to_lab(mean), "cell {cell}");
    }
}

#[test]
fn the_feature_frames_cells_are_what_images_thumbnail_gave() {
    // The averaging was image's thumbnail before it was written out: the same cells on frames
    // of the feature frame's size, random and in runs of one colour.
    let (w, h) = render::FEATURE_FRAME;
    let mut state = 7u64;
    for frame in 0..40 {
        let pixels: Vec<u8> = (0..w * h * 4)
            .map(|i| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1);
                match (frame % 2, i % 4) {
                    (_, 3) => 255,
                    (0, _) => (state >> 56) as u8,
                    // Large flat patches with a little noise, as a rendered frame has.
                    _ => ((i / 4 / 97) as u8).wrapping_mul(37) ^ ((state >> 62) as u8),
                }
            })
            .collect();
        let frame_image = image::RgbaImage::from_raw(w, h, pixels.clone()).unwrap();
        let cells = image::imageops::thumbnail(&frame_image, 25, 19);
        let expected: Vec<f32> = cells
            .pixels()
            .flat_map(|p| kart::cielab::srgb8_to_lab([p.0[0], p.0[1], p.0[2]]))
            .collect();
        assert_eq!(
            render::average_to_lab(&pixels, w, h),
            expected,
            "frame {frame}"
        );
    }
}

#[test]
fn the_kart_task_drives_laps_with_the_expert_and_scores_falls_per_lap() {
    use imitation::rollout::{run_episode, Controller, Labels};
    use imitation::{Env, EpisodeSpec, Split};
    let task = kart::KartEnv::new(oval(), 1).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(task.feature_space().dim(), 1_425);
    let size = imitation::CheckSize {
        episodes: 1,
        max_steps: 10_000,
    };
    imitation::check_env(&task, &kart::PurePursuit::default(), size)
        .unwrap_or_else(|e| panic!("{e}"));
    let spec = EpisodeSpec {
        split: Split::Train,
        iteration: 1,
        index: 0,
        seed: 3,
    };
    let controller: Controller<learners_free::Never> = Controller {
        expert_weight: 1.0,
        learned: None,
        labels: Labels::Every,
        clock: None,
        draw: Default::default(),
        gate: None,
    };
    let episode = run_episode(&task, &PurePursuit::default(), &controller, &spec);
    assert_eq!(episode.metric.value, 0.0, "the expert does not fall");
    let laps_decisions = (task.track.length() / task.dynamics.speed * 5.0).round() as u32;
    assert!(
        episode.steps.abs_diff(laps_decisions) <= 2,
        "{} decisions for a lap of {laps_decisions}",
        episode.steps
    );
    let samples = episode.samples.unwrap();
    assert_eq!(
        samples.len() as u32,
        episode.steps,
        "every visited state is labelled"
    );
    assert!(samples
        .labels()
        .iter()
        .all(|a| a.as_continuous().is_some_and(|s| (-1.0..=1.0).contains(&s))));
}

/// A learned-policy type for roll-outs where only the expert acts.
mod learners_free {
    pub struct Never;
    impl imitation::Policy for Never {
        fn act(&self, _: imitation::FeatureRow<'_>) -> imitation::Action {
            unreachable!("only the expert acts")
        }
    }
}
