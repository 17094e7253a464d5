//! The example cases in `examples/` (README "Flows beyond the specification's cases") are valid
//! case files: each loads, resolves and passes the case validation that `mps run` applies.

#[test]
fn every_example_case_is_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names = vec![];
    for entry in std::fs::read_dir(&dir).expect("examples/") {
        let path = entry.expect("an entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            let spec = path.to_str().expect("a UTF-8 path");
            let case = mps::case::load_spec(spec, &[]).unwrap_or_else(|e| panic!("{spec}: {e}"));
            mps::case::validate(&case, spec).unwrap_or_else(|e| panic!("{spec}: {e}"));
            names.push(case.name);
        }
    }
    names.sort();
    assert_eq!(
        names,
        [
            "brim-full-3d",
            "dam-break-column-3d",
            "dam-break-obstacle-2d",
            "falling-block",
            "regular-waves",
            "solitary-high"
        ]
    );
}
