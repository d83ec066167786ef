//! The CSV of `tetherquad simulate` (SPEC §4): the column contract, one row
//! per recorded [`Sample`], numbers in Rust's shortest round-trip form (so
//! equal runs give byte-identical files).

use crate::physics::sim::Sample;
use std::fmt::Write as _;

/// The fixed leading columns, in order (SPEC §4).
pub const COLUMNS: [&str; 29] = [
    "t", "x", "y", "z", "vx", "vy", "vz", "eq", "ew", "eR", "eW", "tension", "f", "ux", "uy", "uz",
    "m1", "m2", "m3", "energy", "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
];

/// Extra columns after the link end points (an extension; nothing renamed):
/// the desired position `x_d` (NaN-free: 0 where the mode has none), the
/// desired tension `T_d` (0 where none) and whether a limit clipped the input.
pub const EXTRA_COLUMNS: [&str; 5] = ["xd_x", "xd_y", "xd_z", "tension_d", "saturated"];

/// The header line for n links (with the trailing newline).
pub fn header(n: usize) -> String {
    let mut h = COLUMNS.join(",");
    for i in 1..=n {
        let _ = write!(h, ",link{i}_x,link{i}_y,link{i}_z");
    }
    for c in EXTRA_COLUMNS {
        h.push(',');
        h.push_str(c);
    }
    h.push('\n');
    h
}

/// Appends one row for `s` (with the trailing newline) to `out`.
pub fn row(s: &Sample, out: &mut String) {
    let c = &s.control;
    let mut vals = [0.0f64; 29];
    vals[0] = s.t;
    vals[1..4].copy_from_slice(s.x.as_slice());
    vals[4..7].copy_from_slice(s.v.as_slice());
    vals[7] = c.e_q;
    vals[8] = c.e_w;
    vals[9] = c.e_r;
    vals[10] = c.e_big_omega;
    vals[11] = s.tension;
    vals[12] = c.f;
    vals[13..16].copy_from_slice(c.u.as_slice());
    vals[16..19].copy_from_slice(c.moment.as_slice());
    vals[19] = s.energy;
    for r in 0..3 {
        for col in 0..3 {
            vals[20 + 3 * r + col] = s.r[(r, col)];
        }
    }
    for (k, v) in vals.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        let _ = write!(out, "{v:?}");
    }
    for p in &s.link_ends {
        let _ = write!(out, ",{:?},{:?},{:?}", p.x, p.y, p.z);
    }
    let xd = c.x_d.unwrap_or_default();
    let _ = write!(
        out,
        ",{:?},{:?},{:?},{:?},{}",
        xd.x,
        xd.y,
        xd.z,
        c.tension_d.unwrap_or(0.0),
        u8::from(c.saturated)
    );
    out.push('\n');
}
