//! Renders the expert's view 3 s into a lap of a track to `frame.png` (800x600) and prints the
//! adapter: `cargo run --release -p kart --example frame -- tracks/star.txt OUT.png`.
use kart::{render, Dynamics, Kart, PurePursuit, Renderer, Track};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let track = Track::load(std::path::Path::new(
        args.first().map_or("tracks/star.txt", String::as_str),
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let (dynamics, expert) = (Dynamics::default(), PurePursuit::default());
    let mut kart = Kart::at_start(&track);
    for _ in 0..15 {
        let u = expert.steer(&track, &dynamics, &kart);
        kart.decide(&track, &dynamics, u);
    }
    let mut renderer = Renderer::new(&track).unwrap_or_else(|e| panic!("{e}"));
    println!("adapter: {}", renderer.adapter);
    let (w, h) = render::FRAME;
    let pixels = renderer
        .render(&track, &kart, render::FRAME)
        .unwrap_or_else(|e| panic!("{e}"));
    let path = args.get(1).map_or("frame.png", String::as_str);
    image::save_buffer(path, &pixels, w, h, image::ColorType::Rgba8).expect("write the PNG");
}
