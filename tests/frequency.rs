//! The frequency-domain commands: frf, dispersion, green.

use crate::util::{run, TempDir};

fn read(p: &std::path::Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn frf_sweep_writes_units_in_header_and_both_methods_agree() {
    let d = TempDir::new("frf-sweep");
    let mut tables = Vec::new();
    for m in ["direct", "modal"] {
        let out = format!("frf-{m}.csv");
        let (code, stdout, stderr) = run(
            &[
                "frf",
                "ring-fe-foundation",
                "--speed-kmh",
                "108",
                "--respond",
                "150:radial,140:tangential,60:x",
                "--freq-hz",
                "10:1000:34",
                "--method",
                m,
                "-o",
                &out,
                "--plot",
                &format!("frf-{m}.png"),
            ],
            d.path(),
        );
        assert_eq!(code, 0, "stdout: {stdout}\nstderr: {stderr}");
        assert!(d.join(&format!("frf-{m}.png")).exists());
        tables.push(read(&d.join(&out)));
    }
    let header = tables[0].lines().next().unwrap();
    assert_eq!(header, "frequency_hz,node,dir,re_m_per_n,im_m_per_n,mag_m_per_n,phase_deg");
    assert_eq!(tables[0].lines().count(), 1 + 34 * 3);
    // CSV values are printed to 10 significant digits: agreement to ~1e-8 of the magnitude.
    for (a, b) in tables[0].lines().skip(1).zip(tables[1].lines().skip(1)) {
        let fa: Vec<&str> = a.split(',').collect();
        let fb: Vec<&str> = b.split(',').collect();
        let (ma, mb): (f64, f64) = (fa[5].parse().unwrap(), fb[5].parse().unwrap());
        assert!((ma - mb).abs() <= 1e-8 * ma.abs().max(1e-30), "direct {a} vs modal {b}");
    }
}

#[test]
fn frf_at_frequencies_gives_level_against_angle_with_sides() {
    let d = TempDir::new("frf-angle");
    let (code, stdout, stderr) = run(
        &["frf", "ring-fe-foundation", "--spin-rad-per-s", "-100", "--at-freq-hz", "250,500,1000", "-o", "pos.csv", "--plot", "pos.svg"],
        d.path(),
    );
    assert_eq!(code, 0, "stdout: {stdout}\nstderr: {stderr}");
    let t = read(&d.join("pos.csv"));
    let mut lines = t.lines();
    assert_eq!(
        lines.next().unwrap(),
        "frequency_hz,node,angle_from_contact_deg,side,level_db_re_1m_per_n,re_m_per_n,im_m_per_n"
    );
    assert_eq!(t.lines().count(), 1 + 3 * 200);
    // Ω < 0: node 149 (θ just below −90°) is 1.8° downstream.
    let row = t.lines().find(|l| l.starts_with("250,149,")).unwrap();
    assert!(row.contains(",1.800000,downstream,"), "{row}");
    assert!(d.join("pos.svg").exists());
    assert!(stdout.contains("mean_dB_downstream"), "{stdout}");
}

#[test]
fn dispersion_writes_both_sides_and_a_plot() {
    let d = TempDir::new("dispersion");
    let (code, stdout, stderr) = run(
        &["dispersion", "ring-analytic", "--damping", "modal:0.01", "--speed-kmh", "30", "--freq-hz", "0:300:61", "--max-n", "12", "-o", "d.csv", "--plot", "d.png"],
        d.path(),
    );
    assert_eq!(code, 0, "stdout: {stdout}\nstderr: {stderr}");
    let t = read(&d.join("d.csv"));
    assert_eq!(t.lines().next().unwrap(), "side,frequency_hz,n,wavenumber_per_m,level_db_re_1m_per_n");
    assert_eq!(t.lines().count(), 1 + 2 * 61 * 13);
    assert!(t.lines().any(|l| l.starts_with("downstream,")) && t.lines().any(|l| l.starts_with("upstream,")));
    assert!(d.join("d.png").exists());
    assert!(stdout.contains("Kim–Bolton"), "{stdout}");
}

#[test]
fn green_writes_npz_and_reports_errors() {
    let d = TempDir::new("green");
    let (code, stdout, stderr) =
        run(&["green", "ring-fe-foundation", "--speed-kmh", "108", "--sample-rate-hz", "20000", "--patch-deg", "10", "-o", "g.npz"], d.path());
    assert_eq!(code, 0, "stdout: {stdout}\nstderr: {stderr}");
    let b = std::fs::read(d.join("g.npz")).unwrap();
    assert_eq!(&b[..2], b"PK");
    for s in ["length L =", "h_0 diagonal", "wrap-around", "IFFT vs exact"] {
        assert!(stdout.contains(s), "missing '{s}' in {stdout}");
    }
    assert!(stdout.contains("5 patch points"), "{stdout}");
}

#[test]
fn bad_frequency_command_input_gives_one_error_line_and_exit_2() {
    let d = TempDir::new("freq-bad");
    let cases: [&[&str]; 9] = [
        &["frf", "ring-fe-foundation", "--excite", "150:sideways"],
        &["frf", "ring-fe-foundation", "--excite", "999:radial"],
        &["frf", "ring-fe-foundation", "--excite", "radial"],
        &["frf", "ring-fe-foundation", "--respond", "150:radial,12x:radial"],
        &["frf", "ring-fe-foundation", "--freq-hz", "0:1000"],
        &["frf", "ring-fe-foundation", "--freq-hz", "0:1000:0"],
        &["frf", "ring-fe-foundation", "--excite", "150:lateral"],
        &["dispersion", "ring-fe-foundation", "--speed-kmh=-5"],
        &["green", "ring-fe-foundation", "--sample-rate-hz", "0"],
    ];
    for args in cases {
        let (code, stdout, stderr) = run(args, d.path());
        assert_eq!(code, 2, "{args:?}: exit {code}\nstdout: {stdout}\nstderr: {stderr}");
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: expected one error line, got {stderr}");
        assert!(lines[0].starts_with("rolltyre: error:"), "{args:?}: {stderr}");
    }
}
