// The planar torsional-lateral model with sliding friction, mirroring
// `crate::dynamics::model::planar` operation for operation: the friction model's acceleration
// a_f (as `friction.wgsl`, no per-trajectory relief), the arm sums
//   t_1 = sum_j farm1_j n_j, t_2 = sum_j farm2_j n_j, t_s = sum_j fsign_j n_j (n_j = kbar_j p_j),
// the normal force w = (g - a_f) - madd(mu rho_1, t_1, (mu rho_2) t_2), the gears' base-circle
// forces w_i = madd(mu, t_i, w), the multi-DOF bodies (as `mdof.wgsl`) with a_0 = a_f, w, w_i,
// and the cross bearings
//   x_1'' = madd(nmkx1, x_1, madd(nmgx1, x_1', mmx1 t_s)), x_2'' with nmmx2.
// Tangent by the same combinations.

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

fn k0(c: Consts, ph: Phase) -> V {
    return madd(ph.kbar_0, madd(c.mu_rho1, ph.farm1_0, c.mu_rho2 * ph.farm2_0), ph.kbar_0);
}

fn k1(c: Consts, ph: Phase) -> V {
    return madd(ph.kbar_1, madd(c.mu_rho1, ph.farm1_1, c.mu_rho2 * ph.farm2_1), ph.kbar_1);
}

fn k2(c: Consts, ph: Phase) -> V {
    return madd(ph.kbar_2, madd(c.mu_rho1, ph.farm1_2, c.mu_rho2 * ph.farm2_2), ph.kbar_2);
}

// [t_1, t_2, t_s] of the pair forces n_j, from slot 0 by multiply-adds.
fn sum_a1(ph: Phase, n0: V, n1: V, n2: V) -> V {
    return madd(ph.farm1_2, n2, madd(ph.farm1_1, n1, ph.farm1_0 * n0));
}

fn sum_a2(ph: Phase, n0: V, n1: V, n2: V) -> V {
    return madd(ph.farm2_2, n2, madd(ph.farm2_1, n1, ph.farm2_0 * n0));
}

fn sum_sg(ph: Phase, n0: V, n1: V, n2: V) -> V {
    return madd(ph.fsign_2, n2, madd(ph.fsign_1, n1, ph.fsign_0 * n0));
}

fn rhs(c: Consts, ph: Phase, y: S) -> Stage {
    let zero = V(0.0);
    let g = madd(c.fh_w2, ph.cos, c.load);
    var acc = madd(c.neg_two_xi, y.v, g);
    let u = y.x + c.neg_backlash;
    let u0 = u - ph.ebar_0;
    let p0 = select(zero, u0, u0 > zero);
    acc = madd(-k0(c, ph), p0, acc);
    let u1 = u - ph.ebar_1;
    let p1 = select(zero, u1, u1 > zero);
    acc = madd(-k1(c, ph), p1, acc);
    let u2 = u - ph.ebar_2;
    let p2 = select(zero, u2, u2 > zero);
    acc = madd(-k2(c, ph), p2, acc);
    let wb = y.x + c.backlash;
    let q = select(zero, wb, wb < zero);
    let af = madd(-ph.kbar_back, q, acc);
    let n0 = ph.kbar_0 * p0;
    let n1 = ph.kbar_1 * p1;
    let n2 = ph.kbar_2 * p2;
    let t1 = sum_a1(ph, n0, n1, n2);
    let t2 = sum_a2(ph, n0, n1, n2);
    let ts = sum_sg(ph, n0, n1, n2);
    let w = (g - af) - madd(c.mu_rho1, t1, c.mu_rho2 * t2);
    let w1 = madd(c.mu, t1, w);
    let w2 = madd(c.mu, t2, w);
    let g1 = dead_zone(y.y1, c.ncl1, c.cl1);
    let g2 = dead_zone(y.y2, c.ncl2, c.cl2);
    let ay1 = madd(c.nmk1, g1, madd(c.nmg1, y.vy1, c.nmu1 * w));
    let ay2 = madd(c.nmk2, g2, madd(c.nmg2, y.vy2, c.mu2 * w));
    let s1 = madd(c.sig1, y.p1, c.gs1 * y.vp1);
    let s2 = madd(c.sig2, y.p2, c.gs2 * y.vp2);
    let ap1 = madd(c.na1, s1, madd(c.rho1, w1, c.nrl1));
    let ap2 = madd(c.na2, s2, madd(c.rho2, w2, c.nrl2));
    let ax = af + madd(c.rho1, s1, madd(c.rho2, s2, ay1 - ay2));
    let ax1 = madd(c.nmkx1, y.x1, madd(c.nmgx1, y.vx1, c.mmx1 * ts));
    let ax2 = madd(c.nmkx2, y.x2, madd(c.nmgx2, y.vx2, c.nmmx2 * ts));
    return Stage(
        S(y.v, ax, y.vy1, ay1, y.vy2, ay2, y.vp1, ap1, y.vp2, ap2, y.vx1, ax1, y.vx2, ax2),
        Aux(p0, p1, p2, q, g1, g2),
    );
}

fn tangent(c: Consts, ph: Phase, aux: Aux, d: S) -> S {
    let zero = V(0.0);
    var ks = select(zero, k0(c, ph), aux.p0 != zero);
    ks = ks + select(zero, k1(c, ph), aux.p1 != zero);
    ks = ks + select(zero, k2(c, ph), aux.p2 != zero);
    ks = ks + select(zero, ph.kbar_back, aux.q != zero);
    let daf = madd(-ks, d.x, c.neg_two_xi * d.v);
    let dn0 = select(zero, ph.kbar_0 * d.x, aux.p0 != zero);
    let dn1 = select(zero, ph.kbar_1 * d.x, aux.p1 != zero);
    let dn2 = select(zero, ph.kbar_2 * d.x, aux.p2 != zero);
    let dt1 = sum_a1(ph, dn0, dn1, dn2);
    let dt2 = sum_a2(ph, dn0, dn1, dn2);
    let dts = sum_sg(ph, dn0, dn1, dn2);
    let dw = -daf - madd(c.mu_rho1, dt1, c.mu_rho2 * dt2);
    let dw1 = madd(c.mu, dt1, dw);
    let dw2 = madd(c.mu, dt2, dw);
    let dg1 = select(zero, d.y1, aux.g1 != zero);
    let dg2 = select(zero, d.y2, aux.g2 != zero);
    let day1 = madd(c.nmk1, dg1, madd(c.nmg1, d.vy1, c.nmu1 * dw));
    let day2 = madd(c.nmk2, dg2, madd(c.nmg2, d.vy2, c.mu2 * dw));
    let ds1 = madd(c.sig1, d.p1, c.gs1 * d.vp1);
    let ds2 = madd(c.sig2, d.p2, c.gs2 * d.vp2);
    let dap1 = madd(c.na1, ds1, c.rho1 * dw1);
    let dap2 = madd(c.na2, ds2, c.rho2 * dw2);
    let dax = daf + madd(c.rho1, ds1, madd(c.rho2, ds2, day1 - day2));
    let dax1 = madd(c.nmkx1, d.x1, madd(c.nmgx1, d.vx1, c.mmx1 * dts));
    let dax2 = madd(c.nmkx2, d.x2, madd(c.nmgx2, d.vx2, c.nmmx2 * dts));
    return S(d.v, dax, d.vy1, day1, d.vy2, day2, d.vp1, dap1, d.vp2, dap2, d.vx1, dax1, d.vx2, dax2);
}

// The normal mesh forces at y (`pairwise::mesh_forces`, the penetrations of `rhs`):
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
