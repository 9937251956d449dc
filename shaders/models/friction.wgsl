// The pair-wise contact model with each pair's sliding friction, mirroring
// `crate::dynamics::model::friction` operation for operation: the pair-wise model's
// (`pairwise.wgsl`) with each slot's stiffness kbar_j replaced by
//   k_j = madd(kbar_j, madd(mu rho_1, farm1_j, (mu rho_2) farm2_j), kbar_j)
// (kbar_j (1 + mu lambda_j), lambda_j = rho_1 a1_j + rho_2 a2_j, the signed friction arms of the
// tables); tangent: as the pair-wise model's with k_j.

// The engaged-pair penetrations p_0, p_1, p_2 and the back-side q (0 where not in contact).
struct Aux {
    p0: V,
    p1: V,
    p2: V,
    q: V,
}

struct Stage {
    k: S,
    aux: Aux,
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

fn rhs(c: Consts, ph: Phase, y: S) -> Stage {
    let zero = V(0.0);
    let g = madd(c.fh_w2, ph.cos, c.load);
    var acc = madd(c.neg_two_xi, y.v, g);
    let u = y.x + c.neg_backlash;
    let u0 = u - madd(c.tip_relief_um, ph.rbar_0, ph.ebar_0);
    let p0 = select(zero, u0, u0 > zero);
    acc = madd(-k0(c, ph), p0, acc);
    let u1 = u - madd(c.tip_relief_um, ph.rbar_1, ph.ebar_1);
    let p1 = select(zero, u1, u1 > zero);
    acc = madd(-k1(c, ph), p1, acc);
    let u2 = u - madd(c.tip_relief_um, ph.rbar_2, ph.ebar_2);
    let p2 = select(zero, u2, u2 > zero);
    acc = madd(-k2(c, ph), p2, acc);
    let w = y.x + c.backlash;
    let q = select(zero, w, w < zero);
    return Stage(S(y.v, madd(-ph.kbar_back, q, acc)), Aux(p0, p1, p2, q));
}

fn tangent(c: Consts, ph: Phase, aux: Aux, d: S) -> S {
    let zero = V(0.0);
    var ks = select(zero, k0(c, ph), aux.p0 != zero);
    ks = ks + select(zero, k1(c, ph), aux.p1 != zero);
    ks = ks + select(zero, k2(c, ph), aux.p2 != zero);
    ks = ks + select(zero, ph.kbar_back, aux.q != zero);
    return S(d.v, madd(-ks, d.x, c.neg_two_xi * d.v));
}

// The normal mesh forces at y (as `pairwise.wgsl`'s `contact`: friction acts across the line
// of action): drive = sum_j kbar_j p_j from pair 0 by madd, back = kbar_back min(x + b, 0).
fn contact(c: Consts, ph: Phase, y: S) -> Forces {
    let zero = V(0.0);
    let u = y.x + c.neg_backlash;
    let u0 = u - madd(c.tip_relief_um, ph.rbar_0, ph.ebar_0);
    var drive = ph.kbar_0 * select(zero, u0, u0 > zero);
    let u1 = u - madd(c.tip_relief_um, ph.rbar_1, ph.ebar_1);
    drive = madd(ph.kbar_1, select(zero, u1, u1 > zero), drive);
    let u2 = u - madd(c.tip_relief_um, ph.rbar_2, ph.ebar_2);
    drive = madd(ph.kbar_2, select(zero, u2, u2 > zero), drive);
    let w = y.x + c.backlash;
    return Forces(drive, ph.kbar_back * select(zero, w, w < zero));
}
