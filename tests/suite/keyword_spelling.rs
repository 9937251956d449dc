//! Library messages as the Python package passes them on (`error::keyword_spelling`, issue 22):
//! every CLI flag named as the keyword argument the wrapper renames it to, in the allowed-value
//! part too, and nothing else touched.

use gearwear::error::{keyword_spelling, with_keyword_spelling, Error};

#[test]
fn flags_become_keywords() {
    let k = keyword_spelling;
    assert_eq!(
        k("a driven speed, rpm (or give --profile FILE)"),
        "a driven speed, rpm (or give profile=FILE)"
    );
    assert_eq!(k("--wear-tol"), "wear_tol");
    assert_eq!(
        k("a speed other than --from-rpm (600): a constant speed"),
        "a speed other than from_rpm (600): a constant speed"
    );
    assert_eq!(k("raise --wear-tol."), "raise wear_tol.");
    assert_eq!(k("--over-periods N, or --over"), "over_periods=N, or over");
    // A following word in lower case is not a placeholder; arrows and dashes inside words stay.
    assert_eq!(
        k("not together with --profile a.csv"),
        "not together with profile a.csv"
    );
    assert_eq!(
        k("P4 --> P2, a--b, -- x, --5"),
        "P4 --> P2, a--b, -- x, --5"
    );
    assert_eq!(k("µm --x0 Ä"), "µm x0 Ä");
}

#[test]
fn every_part_of_an_error_is_renamed() {
    let e = with_keyword_spelling(Error::invalid(
        "--to-rpm",
        "--from-rpm's 600",
        "other than --from-rpm (or give --profile FILE)",
    ));
    match e {
        Error::InvalidInput {
            field,
            value,
            allowed,
        } => {
            assert_eq!(field, "to_rpm");
            assert_eq!(value, "from_rpm's 600");
            assert_eq!(allowed, "other than from_rpm (or give profile=FILE)");
        }
        other => panic!("{other}"),
    }
    let n = with_keyword_spelling(Error::Numerical("raise --wear-tol".into()));
    assert_eq!(n.to_string(), "numerical failure: raise wear_tol");
}
