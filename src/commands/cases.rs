//! `roughbed cases`: list the bundled cases, or print one.

use physics::Case;

use super::{InputError, Verbosity};

/// The bundled case files (`cases/*.toml`), compiled into the binary.
pub const BUNDLED: &[(&str, &str)] = physics::BUNDLED_CASES;

const EXAMPLES: &str = "\
Examples:
  roughbed cases                      list the bundled cases
  roughbed cases laminar > my.toml    write the laminar case to a file to edit
  roughbed column my.toml             run it";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Print the TOML text of this bundled case.
    #[arg(value_name = "NAME")]
    pub name: Option<String>,
}

pub fn run(args: Args, _v: Verbosity) -> anyhow::Result<()> {
    match args.name {
        None => {
            println!("bundled cases (files in cases/; the first is the default):");
            for (name, text) in BUNDLED {
                let case = Case::from_toml(text, &format!("cases/{name}.toml"), &[])?;
                println!("  {name:<12} {}", case.description);
            }
            Ok(())
        }
        Some(n) => match BUNDLED.iter().find(|(name, _)| *name == n) {
            Some((_, text)) => {
                print!("{text}");
                Ok(())
            }
            None => {
                let names: Vec<&str> = BUNDLED.iter().map(|c| c.0).collect();
                Err(InputError(format!(
                    "no bundled case `{n}`; bundled cases: {}",
                    names.join(", ")
                ))
                .into())
            }
        },
    }
}
