//! `dagger-lab`: the command line of the lab (see the library, `src/lib.rs`, for what it runs).

fn main() -> std::process::ExitCode {
    dagger_lab::rasterise_on_the_calling_thread();
    match dagger_lab::run_from(std::env::args_os(), dagger_lab::Workers::Global) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // A bad command line: clap's message and exit status (2).
        Err(e) if e.is::<clap::Error>() => {
            let usage = e.downcast::<clap::Error>().expect("checked above");
            let _ = usage.print();
            std::process::ExitCode::from(u8::try_from(usage.exit_code()).unwrap_or(2))
        }
        Err(e) => {
            // The whole chain of causes, one line, without a backtrace: these are messages for users.
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
