//! The `sctc` command line: parses arguments, calls the library, maps errors to exit codes.

fn main() {
    println!("sctc");
}
