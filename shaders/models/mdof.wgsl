// The torsional-lateral multi-degree-of-freedom model, mirroring `crate::dynamics::model::mdof`
// operation for operation: the pair-wise model's acceleration a0 (same operations as
// `pairwise.wgsl`), the mesh force w = g - a0, the bearing accelerations
//   a_yi = madd(-mu_i kappa_i, g_i(y_i), madd(-mu_i gamma_i, y_i', -+mu_i w)),
// the shaft forces s_i = madd(sigma_i, p_i, gamma_si p_i') and accelerations
//   a_pi = madd(-(rho_m|L + rho_i), s_i, madd(rho_i, w, -(rho_i F_m))),
// and x'' = a0 + madd(rho_1, s_1, madd(rho_2, s_2, a_y1 - a_y2)). Tangent by the same
// combinations with dw = -da0.

// The engaged-pair penetrations, the back-side q and the bearing dead-zone values g_1, g_2.
struct Aux {
    p0: V,
    p1: V,
    p2: V,
    q: V,
    g1: V,
    g2: V,
}

struct Stage {
    k: S,
    aux: Aux,
}

// y - clamp(y, -c, c) by selects, as `rk4::dead_zone_edges`.
fn dead_zone(x: V, nb: V, b: V) -> V {
    let lo = select(nb, x, x > nb);
    let c = select(b, lo, lo < b);
    return x - c;
}

fn rhs(c: Consts, ph: Phase, y: S) -> Stage {
    let zero = V(0.0);
    let g = madd(c.fh_w2, ph.cos, c.load);
    var acc = madd(c.neg_two_xi, y.v, g);
    let u = y.x + c.neg_backlash;
    let u0 = u - ph.ebar_0;
    let p0 = select(zero, u0, u0 > zero);
    acc = madd(-ph.kbar_0, p0, acc);
    let u1 = u - ph.ebar_1;
    let p1 = select(zero, u1, u1 > zero);
    acc = madd(-ph.kbar_1, p1, acc);
    let u2 = u - ph.ebar_2;
    let p2 = select(zero, u2, u2 > zero);
    acc = madd(-ph.kbar_2, p2, acc);
    let wb = y.x + c.backlash;
    let q = select(zero, wb, wb < zero);
    let a0 = madd(-ph.kbar_back, q, acc);
    let w = g - a0;
    let g1 = dead_zone(y.y1, c.ncl1, c.cl1);
    let g2 = dead_zone(y.y2, c.ncl2, c.cl2);
    let ay1 = madd(c.nmk1, g1, madd(c.nmg1, y.vy1, c.nmu1 * w));
    let ay2 = madd(c.nmk2, g2, madd(c.nmg2, y.vy2, c.mu2 * w));
    let s1 = madd(c.sig1, y.p1, c.gs1 * y.vp1);
    let s2 = madd(c.sig2, y.p2, c.gs2 * y.vp2);
    let ap1 = madd(c.na1, s1, madd(c.rho1, w, c.nrl1));
    let ap2 = madd(c.na2, s2, madd(c.rho2, w, c.nrl2));
    let ax = a0 + madd(c.rho1, s1, madd(c.rho2, s2, ay1 - ay2));
    return Stage(S(y.v, ax, y.vy1, ay1, y.vy2, ay2, y.vp1, ap1, y.vp2, ap2), Aux(p0, p1, p2, q, g1, g2));
}

fn tangent(c: Consts, ph: Phase, aux: Aux, d: S) -> S {
    let zero = V(0.0);
    var ks = select(zero, ph.kbar_0, aux.p0 != zero);
    ks = ks + select(zero, ph.kbar_1, aux.p1 != zero);
    ks = ks + select(zero, ph.kbar_2, aux.p2 != zero);
    ks = ks + select(zero, ph.kbar_back, aux.q != zero);
    let da0 = madd(-ks, d.x, c.neg_two_xi * d.v);
    let dw = -da0;
    let dg1 = select(zero, d.y1, aux.g1 != zero);
    let dg2 = select(zero, d.y2, aux.g2 != zero);
    let day1 = madd(c.nmk1, dg1, madd(c.nmg1, d.vy1, c.nmu1 * dw));
    let day2 = madd(c.nmk2, dg2, madd(c.nmg2, d.vy2, c.mu2 * dw));
    let ds1 = madd(c.sig1, d.p1, c.gs1 * d.vp1);
    let ds2 = madd(c.sig2, d.p2, c.gs2 * d.vp2);
    let dap1 = madd(c.na1, ds1, c.rho1 * dw);
    let dap2 = madd(c.na2, ds2, c.rho2 * dw);
    let dax = da0 + madd(c.rho1, ds1, madd(c.rho2, ds2, day1 - day2));
    return S(d.v, dax, d.vy1, day1, d.vy2, day2, d.vp1, dap1, d.vp2, dap2);
}

// The mesh forces at y (`pairwise::mesh_forces`, the penetrations of `rhs`):
// drive = sum_j kbar_j p_j from pair 0 by madd, back = kbar_back min(x + b, 0).
fn contact(c: Consts, ph: Phase, y: S) -> Forces {
    let zero = V(0.0);
    let u = y.x + c.neg_backlash;
    let u0 = u - ph.ebar_0;
    var drive = ph.kbar_0 * select(zero, u0, u0 > zero);
    let u1 = u - ph.ebar_1;
    drive = madd(ph.kbar_1, select(zero, u1, u1 > zero), drive);
    let u2 = u - ph.ebar_2;
    drive = madd(ph.kbar_2, select(zero, u2, u2 > zero), drive);
    let w = y.x + c.backlash;
    return Forces(drive, ph.kbar_back * select(zero, w, w < zero));
}
