//! Prints a generated stage (the 2009 competition's) in the lab's level format:
//! `cargo run -p platformer --example show_level -- SEED DIFFICULTY`.
fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("numbers"))
        .collect();
    let (seed, difficulty) = (
        args.first().copied().unwrap_or(1),
        args.get(1).copied().unwrap_or(5),
    );
    print!(
        "{}",
        platformer::comp2009::generate(seed, difficulty as u32).to_text()
    );
}
