//! `dagger-lab`: the command line of the lab (see the library, `src/lib.rs`, for what it runs).

fn main() -> std::process::ExitCode {
    dagger_lab::rasterise_on_the_calling_thread();
    let args: Vec<std::ffi::OsString> = std::env::args_os().collect();
    // A bad command line exits as clap makes it (its message, exit status 2).
    if let Err(e) = dagger_lab::command().try_get_matches_from(&args) {
        e.exit();
    }
    match dagger_lab::run_from(args, dagger_lab::Workers::Global) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // The whole chain of causes, one line, without a backtrace: these are messages for users.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
