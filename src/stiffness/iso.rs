//! ISO 6336-1 single-stiffness estimate (method B), an independent magnitude check of the
//! potential-energy mesh stiffness (physics.md §3).

use crate::gear::GearPair;
use serde::Serialize;

/// ISO 6336-1 `C1..C9` for `q'` (mm um / N).
pub const ISO_C: [f64; 9] = [
    0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182,
];

/// The ISO estimate of the pair.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct IsoStiffness {
    /// Theoretical single stiffness `c'_th = 1 / q'`, N/(mm um).
    pub single_n_per_mm_um: f64,
    /// Mesh stiffness per face width `c_gamma_alpha = c' (0.75 eps + 0.25)`, N/(mm um).
    pub mesh_n_per_mm_um: f64,
    /// `c_gamma_alpha` times the face width, N/m.
    pub mesh_n_per_m: f64,
}

/// ISO 6336-1 theoretical stiffness of a solid spur pair (`zn = z`), without the empirical
/// correction factors (`C_M C_R C_B cos(beta) = 1`).
pub fn iso6336(pair: &GearPair) -> IsoStiffness {
    let (z1, z2) = (pair.driving.teeth as f64, pair.driven.teeth as f64);
    let (x1, x2) = (pair.driving.profile_shift, pair.driven.profile_shift);
    let c = ISO_C;
    let q = c[0]
        + c[1] / z1
        + c[2] / z2
        + c[3] * x1
        + c[4] * x1 / z1
        + c[5] * x2
        + c[6] * x2 / z2
        + c[7] * x1 * x1
        + c[8] * x2 * x2;
    let single = 1.0 / q;
    let mesh = single * (0.75 * pair.contact_ratio + 0.25);
    IsoStiffness {
        single_n_per_mm_um: single,
        mesh_n_per_mm_um: mesh,
        // N/(mm um) x mm of width = N/um = 1e6 N/m.
        mesh_n_per_m: mesh * pair.face_width_m * 1e3 * 1e6,
    }
}
