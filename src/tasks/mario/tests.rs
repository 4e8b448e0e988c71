use super::envs::checked_split;
use super::*;

/// Random folders of level files with links among them (to files, to folders, back up to
/// an ancestor, to the root): every split lists each real file once, in one part only.
#[test]
fn no_split_of_a_linked_folder_ever_shares_a_real_file() {
    use rand::Rng as _;
    let base = std::env::temp_dir().join(format!("dagger-lab-split-{}", std::process::id()));
    let level = "dagger-lab level 1\nname = t\ntime = 30\n---\n........\n........\n\
                 ........\n........\n........\n........\n.S....|.\n########\n";
    for case in 0..60u64 {
        let mut rng = imitation::seed::rng(case, &[7]);
        let root = base.join(format!("case-{case}"));
        let _ = std::fs::remove_dir_all(&root);
        let mut folders = vec![root.clone()];
        for k in 0..rng.random_range(0..4) {
            let parent = folders[rng.random_range(0..folders.len())].clone();
            folders.push(parent.join(format!("d{k}")));
        }
        for f in &folders {
            std::fs::create_dir_all(f).unwrap();
        }
        let mut files = Vec::new();
        for k in 0..rng.random_range(4..12) {
            let path = folders[rng.random_range(0..folders.len())].join(format!("{k}.txt"));
            std::fs::write(&path, level).unwrap();
            files.push(path);
        }
        for k in 0..rng.random_range(0..5) {
            let at = folders[rng.random_range(0..folders.len())].clone();
            let target = if rng.random_bool(0.5) {
                files[rng.random_range(0..files.len())].clone()
            } else {
                folders[rng.random_range(0..folders.len())].clone()
            };
            let name = if target.is_dir() {
                format!("link{k}")
            } else {
                format!("link{k}.txt")
            };
            std::os::unix::fs::symlink(&target, at.join(name)).unwrap();
        }
        let config = MarioConfig {
            levels: Some(root.clone()),
            seed: case,
            ..MarioConfig::default()
        };
        let split = checked_split(&config).unwrap();
        let parts = [&split.train, &split.validation, &split.test];
        let mut seen = std::collections::HashSet::new();
        for path in parts.iter().flat_map(|p| p.iter()) {
            let real = path.canonicalize().unwrap();
            assert!(real.starts_with(root.canonicalize().unwrap()), "{path:?}");
            assert!(
                seen.insert(real),
                "case {case}: {path:?} twice in {parts:?}"
            );
        }
        assert_eq!(seen.len(), files.len(), "case {case}");
        assert!(
            split.test.len() >= 2 && !split.validation.is_empty() && !split.train.is_empty()
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}

/// Parses `text` as a `mario` configuration file named `old.toml`, as `--config` and
/// `--resume` read one.
fn read(text: &str) -> Result<MarioConfig> {
    config::parse_requiring(text, "old.toml", MARIO_REQUIRED)
}

/// The settings `mario FLAGS` (and `--config FILE` with `file`'s text) choose.
fn chosen(flags: &[&str], file: Option<&str>) -> MarioConfig {
    use crate::tasks::Flags as _;
    use clap::{Args as _, FromArgMatches as _};
    let command = MarioFlags::augment_args(clap::Command::new("mario"));
    let matches = command
        .try_get_matches_from(std::iter::once("mario").chain(flags.iter().copied()))
        .unwrap();
    let flags = MarioFlags::from_arg_matches(&matches).unwrap();
    let path = std::env::temp_dir().join(format!("dagger-lab-chosen-{}.toml", std::process::id()));
    if let Some(text) = file {
        std::fs::write(&path, text).unwrap();
    }
    let (config, _) = config::chosen(
        file.map(|_| path.as_path()),
        MARIO_REQUIRED,
        &Mario::other_defaults(),
        |c: &mut MarioConfig| flags.apply(c),
    )
    .unwrap();
    let _ = std::fs::remove_file(&path);
    config
}

#[test]
fn the_rapier_game_has_defaults_of_its_own_under_what_a_file_or_flag_sets() {
    assert_eq!(chosen(&[], None), MarioConfig::default());
    let rapier = MarioConfig::rapier_default();
    assert_eq!(chosen(&["--game", "rapier"], None), rapier);
    assert_ne!((rapier.points, rapier.iterations), (5_000, 20));
    // A flag given wins over the game's default; the rest stay the game's.
    let fewer = chosen(&["--game", "rapier", "--points", "50"], None);
    assert_eq!(fewer, MarioConfig { points: 50, ..rapier.clone() });
    // A file choosing the game: what it sets, and the game's defaults for the rest.
    let file = "game = \"rapier\"\ngenerator = \"comp2009\"\niterations = 3\n";
    let from_file = chosen(&["--eval-stages", "7"], Some(file));
    assert_eq!(
        from_file,
        MarioConfig { iterations: 3, eval_stages: 7, ..rapier.clone() }
    );
    // A file of the framework game, then `--game rapier`: the file's fields stay.
    let file = "game = \"framework\"\ngenerator = \"comp2009\"\npoints = 123\n";
    let switched = chosen(&["--game", "rapier"], Some(file));
    assert_eq!(switched, MarioConfig { points: 123, ..rapier.clone() });
    // A file written in full (a run's config.toml) is read as it stands.
    let written = toml::to_string(&MarioConfig { game: Game::Rapier, ..MarioConfig::default() }).unwrap();
    assert_eq!(chosen(&[], Some(&written)).points, 5_000);
    // The help says both.
    let shown = crate::tasks::shown_defaults::<Mario>();
    let points = &shown.iter().find(|(f, _)| f == "points").unwrap().1;
    assert_eq!(points, &format!("5000; with --game rapier: {}", rapier.points));
    let game = &shown.iter().find(|(f, _)| f == "game").unwrap().1;
    assert_eq!(game, "framework");
}

#[test]
fn a_configuration_without_game_or_generator_is_refused_naming_the_games() {
    // From before the framework's game: no `game`, which meant the old platformer.
    let err = format!("{:#}", read("iterations = 3\n").unwrap_err());
    assert!(
        err.starts_with("old.toml: field `game` is missing")
            && err.contains("old platformer, which was removed")
            && err.contains("`framework` (the Mario AI Framework's game)")
            && err.contains("`rapier` (the lab's physics platformer"),
        "{err}"
    );
    // From before the 2009 generator: no `generator`, which meant the old one.
    let err = format!("{:#}", read("game = \"framework\"\n").unwrap_err());
    assert!(
        err.starts_with("old.toml: field `generator` is missing")
            && err.contains("`comp2009`")
            && err.contains("`framework`")
            && err.contains("`rapier`"),
        "{err}"
    );
    let both = read("game = \"framework\"\ngenerator = \"comp2009\"\n").unwrap();
    assert_eq!(both, MarioConfig::default());
    let written = toml::to_string(&MarioConfig::default()).unwrap();
    assert_eq!(read(&written).unwrap(), MarioConfig::default());
}

#[test]
fn the_old_game_s_names_in_a_configuration_are_refused_naming_file_line_and_field() {
    let err = format!(
        "{:#}",
        read("iterations = 3\ngame = \"ours\"\ngenerator = \"comp2009\"\n").unwrap_err()
    );
    assert!(
        err.starts_with("old.toml:2: field `game`: `ours`: the lab's old platformer was removed")
            && err.contains("`framework` (the Mario AI Framework's game)")
            && err.contains("`rapier` (the lab's physics platformer"),
        "{err}"
    );
    let err = format!(
        "{:#}",
        read("game = \"framework\"\ngenerator = \"ours\"\n").unwrap_err()
    );
    assert!(
        err.starts_with("old.toml:2: field `generator`: `ours`: the lab's old generator")
            && err.contains("old platformer")
            && err.contains("`framework`")
            && err.contains("`rapier`")
            && err.contains("`comp2009`"),
        "{err}"
    );
    let err = format!(
        "{:#}",
        read("game = \"nes\"\ngenerator = \"comp2009\"\n").unwrap_err()
    );
    assert!(
        err.contains("old.toml:1: field `game`: unknown variant `nes`, expected `framework`"),
        "{err}"
    );
    let err = format!(
        "{:#}",
        read("game = \"framework\"\ngenerator = \"comp2009\"\nlevel_format = \"ours\"\n")
            .unwrap_err()
    );
    assert!(
        err.contains("old.toml:3: field `level_format`: `ours`: the lab's own level format is called `lab`"),
        "{err}"
    );
    let lab: MarioConfig =
        read("game = \"framework\"\ngenerator = \"comp2009\"\nlevel_format = \"lab\"\n")
            .unwrap();
    assert_eq!(lab.level_format, ReadFormat::Lab);
}

#[test]
fn a_configuration_without_start_power_starts_in_fire_as_the_mario_ai_benchmark() {
    let plain: MarioConfig = toml::from_str("iterations = 3\n").unwrap();
    assert_eq!(plain.start_power, StartPower::Fire);
    assert_eq!(plain.iterations, 3);
    let small: MarioConfig = toml::from_str("start_power = \"small\"\n").unwrap();
    assert_eq!(small.start_power.rank(), 0);
    let written = toml::to_string(&MarioConfig::default()).unwrap();
    assert!(written.contains("start_power = \"fire\""), "{written}");
}
