//! The Python package (`python/`): built with maturin into a virtual environment and tested
//! with its pytest suite (Gymnasium's env checker on both environments, determinism, the
//! experts, bad keyword arguments, the vectorised platformer, the scikit-learn DAgger example,
//! `dagger_lab.train` on Gymnasium envs, and a Python run of `mario` against this binary's),
//! by `python/test.sh`. Fails, saying what to install, when Python or its venv module is
//! missing.

use std::process::Command;

#[test]
fn the_python_package_builds_and_passes_its_pytest_suite() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/test.sh");
    let output = Command::new("bash")
        .arg(script)
        // The binary a Python run of the lab's own tasks is compared with, byte for byte.
        .env("DAGGER_LAB_CLI", env!("CARGO_BIN_EXE_dagger-lab"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {script} with bash: {e}"));
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "{script} failed (it needs python3 and python3-venv: apt-get install python3 \
         python3-venv; and PyPI for maturin, gymnasium, numpy, pytest, scikit-learn):\n\
         {stdout}\n{stderr}"
    );
    assert!(stdout.contains(" passed"), "{stdout}");
    assert!(!stdout.contains("skipped"), "no test may skip:\n{stdout}");
}
