//! The one integration test binary of sctc. Each module is one area; the
//! modules share helpers such as the libFAUDES oracle in `oracle`.

mod cli_gen;
mod differential;
mod faudes_io;
mod hybrid;
mod oracle;
mod textbook;
