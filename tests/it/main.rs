//! The one integration-test binary; each module tests one stage through the
//! public API. The modules share helpers such as the libFAUDES oracle in
//! `oracle`.

mod cli_gen;
mod codegen;
mod common;
mod differential;
mod faudes_io;
mod hybrid;
mod oracle;
mod paper_faudes;
mod textbook;
