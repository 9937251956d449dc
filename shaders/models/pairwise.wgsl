// The pair-wise contact model, mirroring `crate::dynamics::model::pairwise` operation for
// operation:
//   v' = madd(-kbar_back, min(x + b, 0), acc),  acc = madd(-kbar_j, max(x - b - ebar_j, 0), acc)
// (max and min as selects, `if a > 0 { a } else { 0 }`, exactly the CPU's `max_sel`/`min_sel`)
//   for j = 0, 1, 2, starting from acc = madd(-(2 xi), v, F_m + f_h w^2 cos), where the
//   separation is ebar_j + a rbar_j = madd(a, rbar_j, ebar_j) (a: the trajectory's tip relief);
// tangent: dv' = madd(-ks, dx, -(2 xi) dv), ks = the stiffnesses of the engaged pairs (and of
// the back flank when it is in contact).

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

fn rhs(c: Consts, ph: Phase, y: S) -> Stage {
    let zero = V(0.0);
    let g = madd(c.fh_w2, ph.cos, c.load);
    var acc = madd(c.neg_two_xi, y.v, g);
    let u = y.x + c.neg_backlash;
    let u0 = u - madd(c.tip_relief_um, ph.rbar_0, ph.ebar_0);
    let p0 = select(zero, u0, u0 > zero);
    acc = madd(-ph.kbar_0, p0, acc);
    let u1 = u - madd(c.tip_relief_um, ph.rbar_1, ph.ebar_1);
    let p1 = select(zero, u1, u1 > zero);
    acc = madd(-ph.kbar_1, p1, acc);
    let u2 = u - madd(c.tip_relief_um, ph.rbar_2, ph.ebar_2);
    let p2 = select(zero, u2, u2 > zero);
    acc = madd(-ph.kbar_2, p2, acc);
    let w = y.x + c.backlash;
    let q = select(zero, w, w < zero);
    return Stage(S(y.v, madd(-ph.kbar_back, q, acc)), Aux(p0, p1, p2, q));
}

fn tangent(c: Consts, ph: Phase, aux: Aux, d: S) -> S {
    let zero = V(0.0);
    var ks = select(zero, ph.kbar_0, aux.p0 != zero);
    ks = ks + select(zero, ph.kbar_1, aux.p1 != zero);
    ks = ks + select(zero, ph.kbar_2, aux.p2 != zero);
    ks = ks + select(zero, ph.kbar_back, aux.q != zero);
    return S(d.v, madd(-ks, d.x, c.neg_two_xi * d.v));
}

// The mesh forces at y (`pairwise::mesh_forces`, the penetrations of `rhs`):
// drive = sum_j kbar_j p_j from pair 0 by madd, back = kbar_back min(x + b, 0).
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
