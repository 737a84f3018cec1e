//! The `cavf` command line: parses the arguments and calls the library (`cavf::cli`).

use clap::Parser;

fn main() {
    let cli = cavf::cli::Cli::parse();
    let code = match cavf::cli::main_with(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("cavf: {e}");
            e.code
        }
    };
    std::process::exit(code);
}
