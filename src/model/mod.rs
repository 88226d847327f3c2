//! The model schema: what a model file says, as typed sections, before anything is
//! assembled. Sections that every analysis shares live here, so that no analysis has
//! to import another to read a file (today: the `[identify]` section, read by the
//! torsional model files and used by the closed loop).

pub mod identify;
