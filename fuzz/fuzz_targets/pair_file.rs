//! Fuzz the gear-pair file (`tooth::tables::PairFile`): any text gives a pair or an
//! error, never a panic; a pair that parses is built and its STE table computed at
//! two torques (positions and slices capped so that one execution stays short), and
//! a table that comes back must be finite.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut pair) = gearflex::tooth::tables::PairFile::parse(text, "fuzz_pair.toml") else {
        return;
    };
    pair.positions = Some(pair.positions.unwrap_or(8).clamp(4, 8));
    pair.slices = pair.slices.map(|s| s.clamp(1, 4));
    if let Ok((_, t)) = pair.compute(&[10.0, 100.0]) {
        let rows = t.ste_m.iter().chain(&t.k_n_per_m).chain(&t.loaded_pairs);
        for row in rows {
            assert!(row.iter().all(|v| v.is_finite()), "non-finite STE table");
        }
        assert!(t.contact_ratio.is_finite() && t.overlap_ratio.is_finite());
    }
});
