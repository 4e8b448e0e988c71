//! Each setting's default in its flag's help (`[default: 20]`, and a choice's own where it
//! has one), from the task's `Default`: defaults are written once, in the code that uses them.

use serde::Serialize;

use super::*;

/// Every field of a task's default configuration as the help text shows it (`[default: 20]`),
/// by field name; lists are joined with commas, as the flags take them.
pub fn help_defaults<C: Serialize + Default>() -> Vec<(String, String)> {
    help_defaults_of(&C::default())
}

/// Every field of `config` as the help text shows it, by field name ([`help_defaults`]).
pub fn help_defaults_of<C: Serialize>(config: &C) -> Vec<(String, String)> {
    let table = toml::Table::try_from(config).expect("configurations are tables");
    table
        .into_iter()
        .map(|(field, value)| {
            let shown = match value {
                toml::Value::String(s) => s,
                toml::Value::Array(items) => items
                    .iter()
                    .map(|v| match v {
                        toml::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    })
                    .collect::<Vec<_>>()
                    .join(","),
                other => other.to_string(),
            };
            (field, shown)
        })
        .collect()
}

/// Each field's default as its flag's help shows it: the plain one, and that of each choice
/// with defaults of its own where it differs (`5000; with --game rapier: 1000`).
pub fn shown_defaults<T: Task>() -> Vec<(String, String)> {
    let others: Vec<_> = T::other_defaults()
        .into_iter()
        .map(|other| (other.field, other.when(), help_defaults_of(&other.config)))
        .collect();
    help_defaults::<T::Config>()
        .into_iter()
        .map(|(field, plain)| {
            let mut shown = plain.clone();
            for (chosen, when, defaults) in &others {
                let own = defaults.iter().find(|(f, v)| *f == field && *v != plain);
                if let Some((_, own)) = own.filter(|_| field != *chosen) {
                    shown = format!("{shown}; with {when}: {own}");
                }
            }
            (field, shown)
        })
        .collect()
}

/// Adds `[default: ...]`, from the task's `Default`, to the help of every flag that sets a
/// field of its configuration: defaults are written once, in the code that uses them.
pub fn with_defaults<T: Task>(mut command: clap::Command) -> clap::Command {
    for (field, shown) in shown_defaults::<T>() {
        let id = field.clone();
        if command.get_arguments().any(|a| a.get_id() == id.as_str()) {
            command = command.mut_arg(id, |arg| {
                let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                arg.help(
                    format!("{help} [default: {shown}]")
                        .trim_start()
                        .to_string(),
                )
            });
        }
    }
    command
}

/// The command line with task `T`'s defaults in the help of its settings' flags, wherever
/// they stand: `mario`, `sweep mario`, `frames mario`.
pub fn with_task_defaults<T: Task>(command: clap::Command) -> clap::Command {
    command
        .mut_subcommand(T::NAME, with_defaults::<T>)
        .mut_subcommand("sweep", |sweep| {
            sweep.mut_subcommand(T::NAME, with_defaults::<T>)
        })
        .mut_subcommand("frames", |frames| {
            frames.mut_subcommand(T::NAME, |c| {
                let c = with_defaults::<T>(c);
                match T::drawing() {
                    Some(drawing) => c.mut_arg("decisions", |arg| {
                        let help = arg.get_help().map(ToString::to_string).unwrap_or_default();
                        arg.help(format!("{help} [default: {}]", drawing.decisions))
                    }),
                    None => c,
                }
            })
        })
}
