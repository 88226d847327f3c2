//! Fuzz the measured-data CSV reader (`signal::bundle::Bundle::parse`, with and
//! without a header row): any text gives a bundle or an error, never a panic; a
//! bundle that parses has one value per time in every column, all finite, and a
//! strictly increasing time.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for header in [true, false] {
        let Ok(b) = gearflex::signal::bundle::Bundle::parse(text, "fuzz.csv", header) else {
            continue;
        };
        assert_eq!(b.names.len(), b.columns.len());
        for c in &b.columns {
            assert_eq!(c.len(), b.time_s.len());
            assert!(c.iter().all(|v| v.is_finite()), "non-finite value kept");
        }
        assert!(b.time_s.iter().all(|t| t.is_finite()));
        assert!(
            b.time_s.windows(2).all(|w| w[1] > w[0]),
            "time not strictly increasing"
        );
    }
});
