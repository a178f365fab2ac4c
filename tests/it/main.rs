//! The one integration-test binary; each module tests one stage through the public API.

mod hybrid;
