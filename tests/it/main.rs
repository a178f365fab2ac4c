//! The one integration-test binary; each module tests one stage through the
//! public API. The modules share helpers such as the libFAUDES oracle in
//! `oracle`.

mod build_layout;
mod cli;
mod cli_gen;
mod codegen;
mod common;
mod differential;
mod drawings;
mod faudes_io;
mod followers;
mod formation_cli;
mod formation_designs;
mod formation_lang;
mod fuzz_lang;
mod grammar;
mod hybrid;
mod lang_checks;
mod limits;
mod models;
mod oracle;
mod outputs;
mod paper_faudes;
mod picture_text;
mod report_html;
mod report_json;
mod show_cli;
mod simulate_accuracy;
mod simulate_cli;
mod snapshots_lang;
mod system_tools;
mod team_codegen;
mod team_liveness;
mod textbook;
