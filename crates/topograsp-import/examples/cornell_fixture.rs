//! Writes the synthetic Cornell-format folder of the tests (`topograsp_import::synthetic`) into
//! DIR, to try `topograsp import cornell` and `data.cornell` without the dataset:
//! `cargo run -p topograsp-import --example cornell_fixture -- DIR [plate-first]`.

use topograsp_import::Corners;

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(dir), corners) = (args.first(), args.get(1)) else {
        eprintln!("usage: cornell_fixture DIR [opening-first|plate-first]");
        return std::process::ExitCode::from(2);
    };
    let corners = match Corners::parse(corners.map_or("opening-first", String::as_str)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return std::process::ExitCode::from(2);
        }
    };
    match topograsp_import::synthetic::write_cornell_fixture(std::path::Path::new(dir), corners) {
        Ok(f) => {
            println!(
                "{dir}: {} images with clouds, {} rectangles that become grids ({} corners)",
                f.images.len(),
                f.rects.len(),
                corners.name()
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("writing {dir}: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
