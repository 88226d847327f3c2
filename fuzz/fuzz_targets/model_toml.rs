//! Fuzz the one model loader (`api::Model::from_toml`: the kind of the file, then its
//! schema and checks): any text gives a model or an error, never a panic. A drivetrain
//! or train that loads is also assembled and its natural frequencies computed, which
//! must be finite.
#![no_main]
use gearflex::model::kind::ModelKind;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(model) = gearflex::api::Model::from_toml(text, "fuzz.toml", None) else {
        return;
    };
    if matches!(model.kind(), ModelKind::Drivetrain | ModelKind::Train) {
        if let Ok(sets) = model.modes(Some(8)) {
            for s in &sets {
                assert!(
                    s.frequencies_hz.iter().all(|f| f.is_finite()),
                    "non-finite natural frequency"
                );
            }
        }
    }
});
