//! Draw packing files side by side as one SVG picture (the writer is
//! `polydem::sample::svg`).
//!
//! ```sh
//! cargo run --release --example packing_svg -- docs/book/src/images/packing.svg iso.json "isotropic" v.json "λ = 2.3, V"
//! ```
//!
//! Arguments: the output file, then pairs of packing file and panel title.

use polydem::sample::{Packing, svg};

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 || args.len().is_multiple_of(2) {
        eprintln!("usage: packing_svg OUT.svg PACKING.json TITLE [PACKING.json TITLE ...]");
        return std::process::ExitCode::from(2);
    }
    let mut packings = Vec::new();
    for pair in args[1..].chunks(2) {
        match Packing::read(&pair[0]) {
            Ok(p) => packings.push((p, pair[1].clone())),
            Err(e) => {
                eprintln!("error: {e}");
                return std::process::ExitCode::from(1);
            }
        }
    }
    let panels: Vec<(&Packing, &str)> = packings.iter().map(|(p, t)| (p, t.as_str())).collect();
    if let Err(e) = std::fs::write(&args[0], svg::packings_svg(&panels, 1200.0)) {
        eprintln!("error: {}: {e}", args[0]);
        return std::process::ExitCode::from(1);
    }
    println!("wrote {}", args[0]);
    std::process::ExitCode::SUCCESS
}
