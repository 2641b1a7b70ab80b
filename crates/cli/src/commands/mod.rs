//! One module per command (or per family: `info` holds info, channels and
//! example-config; `linear` holds modes and frf).

pub(crate) mod bench;
pub(crate) mod fmu;
pub(crate) mod info;
pub(crate) mod linear;
pub(crate) mod plot;
pub(crate) mod report;
pub(crate) mod ride;
pub(crate) mod road;
pub(crate) mod simulate;
pub(crate) mod study;
pub(crate) mod validate;
