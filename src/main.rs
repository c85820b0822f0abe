fn main() {
    std::process::exit(platoon::cli::main());
}
