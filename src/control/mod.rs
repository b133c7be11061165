//! The drive's control, apart from the plant it controls: the field-oriented speed and current
//! loops, field weakening, and the position loop around them. Pure: no I/O, no global state.

pub mod drive;
pub mod field_weakening;
pub mod foc;
pub mod pi;
pub mod position;
