//! The text `gearwear response` prints, line by line: a table per chain with 4 significant
//! digits, jumps in words with 3, hysteresis bands only where they have width, no Rust enum
//! names and no 17-digit floats. Expected lines written by hand from the fixture.

use gearwear::io::text::{sig, sig_keep, table};
use gearwear::report::response_out::{chain_label, jump_lines, response_text};
use gearwear::response::{Direction, Hysteresis, Jump, ResponseResult, ResponseStep, SweptParam};

#[test]
fn significant_digits() {
    assert_eq!(sig(0.18614768683591246, 3), "0.186");
    assert_eq!(sig(0.2592992771226633, 3), "0.259");
    assert_eq!(sig(0.9500000000000001, 4), "0.95");
    assert_eq!(sig(0.9600000000000001, 4), "0.96");
    assert_eq!(sig(2e6, 6), "2e6");
    assert_eq!(sig(0.0, 4), "0");
    assert_eq!(sig(12.3456, 4), "12.35");
    assert_eq!(sig(1234.56, 4), "1235");
    assert_eq!(sig(-0.000123456, 3), "-1.23e-4");
    // Rounding that carries into the next decade: 0.99996 at 4 digits is 1.
    assert_eq!(sig(0.99996, 4), "1");
    assert_eq!(sig_keep(0.99996, 4), "1.000");
    assert_eq!(sig_keep(0.261, 4), "0.2610");
    assert_eq!(sig_keep(6.71, 4), "6.710");
    assert_eq!(chain_label(0.04, 0.0), "F_m = 0.04, N = 0");
    assert_eq!(chain_label(0.08, 2e6), "F_m = 0.08, N = 2e6 cycles");
}

#[test]
fn tables_align_on_the_widest_cell() {
    let t = table(
        &["w_h", "RMS"],
        &[
            vec!["0.9".into(), "0.2848".into()],
            vec!["1".into(), "0.26".into()],
        ],
    );
    assert_eq!(t, "w_h  RMS\n---  ------\n0.9  0.2848\n1    0.26\n");
}

fn step(value: f64, direction: Direction, rms: f64, class: &str) -> ResponseStep {
    ResponseStep {
        value,
        direction,
        chain: 0,
        mean: 1.0,
        rms,
        peak_to_peak: 3.0 * rms,
        dynamic_factor: 6.5,
        contact_loss_fraction: 0.7734375,
        back_contact_fraction: 0.0,
        class: class.into(),
        period: None,
    }
}

fn fixture() -> ResponseResult {
    let (w0, w1) = (0.9500000000000001, 0.9600000000000001);
    let up = [
        step(w0, Direction::Up, 0.18614768683591246, "periodic-2"),
        step(w1, Direction::Up, 0.2592992771226633, "periodic-4"),
    ];
    let down = [
        step(w1, Direction::Down, 0.2592992771226633, "periodic-4"),
        step(w0, Direction::Down, 0.2591, "periodic-4"),
    ];
    ResponseResult {
        parameter: SweptParam::Omega,
        steps: up.into_iter().chain(down).collect(),
        jumps: vec![
            Jump {
                direction: Direction::Up,
                chain: 0,
                from: w0,
                to: w1,
                quantity: "rms".into(),
                before: 0.18614768683591246,
                after: 0.2592992771226633,
            },
            Jump {
                direction: Direction::Up,
                chain: 0,
                from: w0,
                to: w1,
                quantity: "peak_to_peak".into(),
                before: 0.5584430605077374,
                after: 0.7778978313679899,
            },
        ],
        hysteresis: vec![
            Hysteresis {
                chain: 0,
                from: 0.8,
                to: 0.8,
                max_rms_difference: 0.0123,
            },
            Hysteresis {
                chain: 0,
                from: 0.9400000000000001,
                to: w0,
                max_rms_difference: 0.07295231316408754,
            },
        ],
    }
}

#[test]
fn a_jump_reads_as_a_result() {
    assert_eq!(
        jump_lines(&fixture().jumps, 0, "w_h"),
        vec!["up-sweep jump at w_h 0.95→0.96: RMS 0.186 → 0.259, peak-to-peak 0.558 → 0.778"]
    );
}

#[test]
fn the_whole_text_line_by_line() {
    let text = response_text(&fixture(), &[chain_label(0.04, 0.0)], "study", "cpu");
    let expected = "\
w_h sweep of 2 values, 1 chain, up and down (study model, backend cpu)

chain 1: F_m = 0.04, N = 0
w_h   RMS up  RMS down  p-p up  p-p down  dyn. factor up  dyn. factor down  contact loss up  contact loss down  class up    class down
----  ------  --------  ------  --------  --------------  ----------------  ---------------  -----------------  ----------  ----------
0.95  0.1861  0.2591    0.5584  0.7773    6.500           6.500             0.7734           0.7734             periodic-2  periodic-4
0.96  0.2593  0.2593    0.7779  0.7779    6.500           6.500             0.7734           0.7734             periodic-4  periodic-4
up-sweep jump at w_h 0.95→0.96: RMS 0.186 → 0.259, peak-to-peak 0.558 → 0.778
hysteresis band w_h 0.94–0.95: the branches' RMS differ by up to 0.0730
the branches' RMS differ at single values: w_h 0.8 (by 0.0123)
";
    assert_eq!(text, expected);
    // No Rust enum names, no long floats.
    assert!(!text.contains("Up") && !text.contains("Down"));
    assert!(!text.contains("00000000"));
}
