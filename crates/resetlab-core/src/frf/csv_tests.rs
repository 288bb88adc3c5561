//! The CSV reader and writer: the layouts it accepts, the round trip, and one test per malformed
//! input, each checking that the one-line message names the line and column.

use super::tests::{data_message, plant, plant_data};
use super::*;
use crate::units::{hz_to_rad_s, log_space};

/// `rows` lines of the plant at 1 … 100 Hz as `freq, dB, degrees` joined by `sep`.
fn plant_lines(rows: usize, sep: &str) -> Vec<String> {
    log_space(1.0, 100.0, rows)
        .into_iter()
        .map(|f| {
            let g = plant(hz_to_rad_s(f));
            let db = 20.0 * g.norm().log10();
            format!("{f:e}{sep}{db:e}{sep}{:e}", g.arg().to_degrees())
        })
        .collect()
}

fn text(header: &str, lines: &[String]) -> String {
    let mut t = String::from(header);
    for l in lines {
        t.push_str(l);
        t.push('\n');
    }
    t
}

/// The one variation of a text, with the plant's values to 1e-12.
fn check_plant(data: &[FrfData], name: &str) {
    assert_eq!(data.len(), 1);
    let d = &data[0];
    assert_eq!(d.name, name);
    assert_eq!(d.len(), 12);
    for (k, &f) in d.freq_hz.iter().enumerate() {
        let g = plant(hz_to_rad_s(f));
        assert!((d.value(k) - g).norm() < 1e-12 * g.norm(), "{name} {f}");
    }
}

#[test]
fn header_spellings_and_separators() {
    let lines = plant_lines(12, ",");
    check_plant(
        &parse_csv(&text("freq_hz,mag_db,phase_deg\n", &lines), "a").unwrap(),
        "a",
    );
    let t = text(
        "\"Frequency (Hz)\", \"Magnitude (dB)\", \"Phase (°)\"\n",
        &lines,
    );
    check_plant(&parse_csv(&t.replace('\n', "\r\n"), "b").unwrap(), "b");
    let semi = plant_lines(12, " ; ");
    check_plant(
        &parse_csv(&text("HZ;dB;Phase_Deg\n", &semi), "c").unwrap(),
        "c",
    );
    let tabs = plant_lines(12, "\t");
    check_plant(
        &parse_csv(&text("f\tmag_db\tphase_deg\n", &tabs), "d").unwrap(),
        "d",
    );
    let spaces = plant_lines(12, "   ");
    let t = format!(
        "\u{feff}# exported by a script\n% units: Hz dB deg\n\n{}",
        text("", &spaces)
    );
    check_plant(&parse_csv(&t, "e").unwrap(), "e");
}

#[test]
fn linear_magnitude_radians_and_real_imaginary_parts() {
    let f = log_space(1.0, 100.0, 12);
    let mut polar = String::from("freq,mag,phase_rad,coherence\n");
    let mut rect = String::from("frequency_hz,Real,Imag\n");
    for &fk in &f {
        let g = plant(hz_to_rad_s(fk));
        polar.push_str(&format!("{fk:e},{:e},{:e},0.99\n", g.norm(), g.arg()));
        rect.push_str(&format!("{fk:e},{:e},{:e}\n", g.re, g.im));
    }
    check_plant(&parse_csv(&polar, "p").unwrap(), "p");
    check_plant(&parse_csv(&rect, "r").unwrap(), "r");
}

#[test]
fn several_variations_by_label_before_or_after_and_without_a_header() {
    let f = log_space(1.0, 100.0, 12);
    let mut t = String::from("freq_hz,mag_db_a,phase_deg_a,B re,B im,phase_deg_a2,mag_db_a2\n");
    let mut plain = String::new();
    for &fk in &f {
        let g = plant(hz_to_rad_s(fk));
        let (db, deg) = (20.0 * g.norm().log10(), g.arg().to_degrees());
        let h = 2.0 * g;
        let (db2, deg2) = (20.0 * h.norm().log10(), h.arg().to_degrees());
        t.push_str(&format!("{fk},{db},{deg},{},{},{deg2},{db2}\n", g.re, g.im));
        plain.push_str(&format!("{fk} {db} {deg} {db2} {deg2}\n"));
    }
    let d = parse_csv(&t, "stage").unwrap();
    let names: Vec<&str> = d.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["stage a", "stage B", "stage a2"]);
    let d = parse_csv(&plain, "stage").unwrap();
    let names: Vec<&str> = d.iter().map(|d| d.name.as_str()).collect();
    assert_eq!(names, ["stage 1", "stage 2"]);
    for (k, &fk) in f.iter().enumerate() {
        let g = 2.0 * plant(hz_to_rad_s(fk));
        assert!((d[1].value(k) - g).norm() < 1e-12 * g.norm());
    }
}

#[test]
fn exported_text_reads_back() {
    let data = plant_data(log_space(0.01, 1e5, 2000));
    let values = data.values();
    let back = parse_csv(&to_csv(&data.freq_hz, &values, CsvFormat::ReIm), "x").unwrap();
    assert_eq!(back[0].freq_hz, data.freq_hz);
    assert_eq!((&back[0].re, &back[0].im), (&data.re, &data.im));
    let t = data.to_csv(CsvFormat::DbDeg);
    assert!(t.starts_with("freq_hz,mag_db,phase_deg\n"));
    let back = parse_csv(&t, "x").unwrap();
    assert_eq!(back[0].freq_hz, data.freq_hz);
    for (k, v) in values.iter().enumerate() {
        assert!((back[0].value(k) - v).norm() <= 4e-15 * v.norm(), "{k}");
    }
    assert!(to_csv(&data.freq_hz, &values, CsvFormat::ReIm).starts_with("freq_hz,re,im\n"));
}

/// The message of a text with `line` (a data line of 12, from line 2 on) replaced.
fn with_line(k: usize, line: &str) -> String {
    let mut lines = plant_lines(12, ",");
    lines[k] = line.to_string();
    data_message(parse_csv(&text("freq_hz,mag_db,phase_deg\n", &lines), "t"))
}

#[test]
fn bad_numbers_name_line_and_column() {
    let m = with_line(3, "3.1,abc,-10");
    assert!(
        m.starts_with("FRF data 't', line 5, column 2: 'abc' in 'mag_db' is not a number"),
        "{m}"
    );
    let m = with_line(0, "NaN,1,2");
    assert!(
        m.contains("line 2, column 1: 'NaN' in 'freq_hz' is not a finite number"),
        "{m}"
    );
    let m = with_line(11, "1000,-inf,2");
    assert!(
        m.contains("line 13, column 2") && m.contains("not a finite number"),
        "{m}"
    );
    let m = with_line(4, "5,1e999,2");
    assert!(
        m.contains("line 6, column 2") && m.contains("not a finite number"),
        "{m}"
    );
    let m = with_line(4, "5,,2");
    assert!(
        m.contains("line 6, column 2: an empty cell in 'mag_db'"),
        "{m}"
    );
    let m = with_line(4, "5,7000,2");
    assert!(
        m.contains("line 6, column 2") && m.contains("±6000 dB"),
        "{m}"
    );
    let lines = plant_lines(12, ";")
        .iter()
        .map(|l| l.replace('.', ","))
        .collect::<Vec<_>>();
    let m = data_message(parse_csv(&text("", &lines), "t"));
    assert!(
        m.contains("line 1, column 2") && m.contains("decimal comma"),
        "{m}"
    );
    let mut lines: Vec<String> = (1..=12).map(|k| format!("{k},1,0")).collect();
    lines[3] = "4,-1,0".into();
    let m = data_message(parse_csv(&text("freq,mag,phase_deg\n", &lines), "t"));
    assert!(
        m.contains("line 5, column 2: the magnitude -1 is outside [0, 1e300]"),
        "{m}"
    );
}

#[test]
fn bad_frequencies_name_line_and_column() {
    let lines = plant_lines(12, ",");
    let repeat = lines[2].replacen(
        lines[2].split(',').next().unwrap(),
        lines[1].split(',').next().unwrap(),
        1,
    );
    let m = with_line(2, &repeat);
    assert!(
        m.contains("line 4, column 1") && m.contains("repeats") && m.contains("of line 3"),
        "{m}"
    );
    let m = with_line(2, "1,-60,0");
    assert!(
        m.contains("line 4, column 1") && m.contains("is below") && m.contains("of line 3"),
        "{m}"
    );
    let m = with_line(0, "0,-60,0");
    assert!(
        m.contains("line 2, column 1: the frequency 0 Hz is not > 0"),
        "{m}"
    );
    let m = with_line(0, "-1,-60,0");
    assert!(
        m.contains("line 2, column 1: the frequency -1 Hz is not > 0"),
        "{m}"
    );
    let m = with_line(11, "2e9,-60,0");
    assert!(
        m.contains("line 13, column 1") && m.contains("outside"),
        "{m}"
    );
}

#[test]
fn too_few_rows_and_too_many() {
    let m = data_message(parse_csv(
        &text("freq_hz,mag_db,phase_deg\n", &plant_lines(7, ",")),
        "t",
    ));
    assert!(
        m.contains("7 rows of data (lines 2 … 8), at least 8 are needed"),
        "{m}"
    );
    let m = data_message(parse_csv("# nothing\n\n", "t"));
    assert!(m.contains("no rows of data"), "{m}");
    let m = data_message(parse_csv("freq_hz,mag_db,phase_deg\n", "t"));
    assert!(m.contains("0 rows of data"), "{m}");
    // 10⁶ rows are read; one more is refused at its line.
    let mut t = String::with_capacity(20 * (FRF_ROWS_MAX + 2));
    t.push_str("f,re,im\n");
    for k in 1..=FRF_ROWS_MAX {
        t.push_str(&format!("{k},1,0\n"));
    }
    let d = parse_csv(&t, "big").unwrap();
    assert_eq!(d[0].len(), FRF_ROWS_MAX);
    t.push_str("1000001,1,0\n");
    let m = data_message(parse_csv(&t, "big"));
    assert!(m.contains("line 1000002: more than 1000000 rows"), "{m}");
}

#[test]
fn header_problems_name_the_column() {
    let lines = plant_lines(12, ",");
    let m = data_message(parse_csv(&text("freq_hz,mag_db\n", &lines), "t"));
    assert!(
        m.contains("line 1, column 2: 'mag_db' needs a phase column (phase_deg or phase_rad)"),
        "{m}"
    );
    let m = data_message(parse_csv(
        &text("freq_hz,mag_db_a,phase_deg_b\n", &lines),
        "t",
    ));
    assert!(
        m.contains("line 1, column 2: 'mag_db_a' needs a phase column (phase_deg_a or"),
        "{m}"
    );
    let m = data_message(parse_csv(&text("freq_hz,re,phase_deg\n", &lines), "t"));
    assert!(
        m.contains("line 1, column 2") && m.contains("not both"),
        "{m}"
    );
    let m = data_message(parse_csv(&text("freq_hz,mag_db,phase\n", &lines), "t"));
    assert!(
        m.contains("line 1, column 3: 'phase' does not say its unit"),
        "{m}"
    );
    let m = data_message(parse_csv(
        &text("freq_hz,mag_db,phase_deg,temp\n", &lines),
        "t",
    ));
    assert!(
        m.contains("line 1, column 4: 'temp' is not a known column"),
        "{m}"
    );
    let m = data_message(parse_csv(&text("hz,f,mag_db,phase_deg\n", &lines), "t"));
    assert!(
        m.contains("line 1, column 2: a second frequency column (column 1"),
        "{m}"
    );
    let m = data_message(parse_csv(&text("mag_db,phase_deg,x\n", &lines), "t"));
    assert!(m.contains("line 1, column 3: 'x' is not a known"), "{m}");
    let m = data_message(parse_csv(&text("mag_db,phase_deg\n", &lines), "t"));
    assert!(
        m.contains("line 1: the header has no frequency column"),
        "{m}"
    );
    let m = data_message(parse_csv(
        &text("freq_hz,mag_db,mag,phase_deg\n", &lines),
        "t",
    ));
    assert!(
        m.contains("line 1, column 3: 'mag' repeats the quantity of column 2"),
        "{m}"
    );
    let m = data_message(parse_csv(&text("# x\n1,2,3,4\n", &lines), "t"));
    assert!(m.contains("line 2: 4 columns; without a header"), "{m}");
}

#[test]
fn ragged_rows_name_line_and_column() {
    let m = with_line(5, "5,-60");
    assert!(
        m.contains("line 7, column 3: missing ('phase_deg'): 2 cells where line 1 has 3"),
        "{m}"
    );
    let m = with_line(5, "5,-60,0,1");
    assert!(
        m.contains("line 7, column 4: 4 cells where line 1 has 3"),
        "{m}"
    );
    let mut lines = plant_lines(12, ",");
    lines[6].push(',');
    let m = data_message(parse_csv(&text("", &lines), "t"));
    assert!(
        m.contains("line 7, column 4: 4 cells where line 1 has 3"),
        "{m}"
    );
}

#[test]
fn binary_junk_is_named_not_parsed() {
    let m = with_line(2, "3,\0\0\u{1}x,0");
    assert!(
        m.contains("line 4, character 3: the control character U+0000: this is not a text file"),
        "{m}"
    );
    let m = with_line(2, "3,-60\r0,0");
    assert!(
        m.contains("line 4, character 6: a carriage return inside a line"),
        "{m}"
    );
    let bytes = [
        b"freq_hz,mag_db,phase_deg\n1,2,".as_slice(),
        &[0xff, 0xfe, 0x00, 0x89],
    ]
    .concat();
    let lossy = String::from_utf8_lossy(&bytes);
    let m = data_message(parse_csv(&lossy, "t"));
    assert!(m.contains("line 2, character 5: U+FFFD"), "{m}");
    // A control byte in a comment is junk too, and a name with one cannot break the line.
    let m = data_message(parse_csv("# \u{7}\n1,2,3\n", "a\nb"));
    assert!(m.starts_with("FRF data 'a?b', line 1, character 3"), "{m}");
}

#[test]
fn random_texts_never_panic_and_fail_on_one_line() {
    // Texts from pieces of real files and junk, cut and joined at random (a fixed LCG).
    const PIECES: &[&str] = &[
        "freq_hz",
        "mag_db",
        "phase_deg",
        "re",
        "im",
        "mag",
        "phase_rad",
        "_a",
        " B",
        ",",
        ";",
        "\t",
        " ",
        "\n",
        "\r\n",
        "#",
        "%",
        "1",
        "2.5",
        "-3e2",
        "1e999",
        "nan",
        "inf",
        "0",
        "-1",
        "\0",
        "\r",
        "\u{fffd}",
        "\"",
        "é",
        "1,5",
        "coh",
        "f",
        "Hz",
        "(deg)",
        "°",
        "\u{feff}",
    ];
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = |m: usize| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize % m
    };
    let mut parsed = 0;
    for _ in 0..3000 {
        let mut t = String::new();
        if next(2) == 0 {
            t.push_str(["freq_hz,mag_db,phase_deg\n", "f re im\n", ""][next(3)]);
        }
        for _ in 0..next(200) {
            t.push_str(PIECES[next(PIECES.len())]);
        }
        // Mostly well-formed rows with a few pieces of junk among them.
        if next(3) == 0 {
            for k in 1..=(5 + next(10)) {
                t.push_str(&format!("{k},{}.5,{}\n", next(100), next(360)));
            }
        }
        match parse_csv(&t, "fuzz") {
            Ok(data) => {
                parsed += 1;
                for d in &data {
                    let _ = FrfInterp::new(d);
                }
            }
            Err(e) => assert!(!e.to_string().contains('\n'), "{e}"),
        }
    }
    assert!(parsed > 0);
}
