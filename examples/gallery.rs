//! Writes the figure gallery, docs/figures.md and docs/figures/gallery/: every kind of
//! figure jounce draws (`jounce::gallery`). Run from the repository root:
//! `cargo run --release --example gallery`.

fn main() {
    match jounce::gallery::write(std::path::Path::new(".")) {
        Ok(files) => files.iter().for_each(|f| println!("wrote {f}")),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
