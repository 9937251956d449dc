// The study's single-degree-of-freedom model (physics.md §5), mirroring
// `crate::dynamics::model::study` operation for operation:
//   x' = v,  v' = madd(-kbar, f(x), madd(-(2 xi), v, F_m + f_h w^2 cos)),  f(x) = x - clamp(x, -b, b)
// tangent: dx' = dv, dv' = madd(-(kbar if f(x) != 0 else 0), dx, -(2 xi) dv).
// `S`, `Consts` and `Phase` are generated from the Rust model's field lists
// (`backend::gpu::layout`); this part holds only the physics.

// What the tangent reuses from a stage: the dead-zone value f(x).
alias Aux = V;

struct Stage {
    k: S,
    aux: Aux,
}

// The backlash (dead zone) f(x) = x - min(max(x, -b), b), as `rk4::dead_zone_edges`; selects,
// not branches, so the SIMD lanes never diverge here.
fn dead_zone(x: V, nb: V, b: V) -> V {
    let lo = select(nb, x, x > nb);
    let c = select(b, lo, lo < b);
    return x - c;
}

fn rhs(c: Consts, ph: Phase, y: S) -> Stage {
    let g = madd(c.fh_w2, ph.cos, c.load);
    let f = dead_zone(y.x, c.neg_backlash, c.backlash);
    let a = madd(-ph.kbar, f, madd(c.neg_two_xi, y.v, g));
    return Stage(S(y.v, a), f);
}

fn tangent(c: Consts, ph: Phase, aux: Aux, d: S) -> S {
    let ks = select(V(0.0), ph.kbar, aux != V(0.0));
    return S(d.v, madd(-ks, d.x, c.neg_two_xi * d.v));
}

// The mesh forces at y (`StudyModel::contact_forces`): kbar max(x - b, 0), kbar min(x + b, 0).
fn contact(c: Consts, ph: Phase, y: S) -> Forces {
    let zero = V(0.0);
    let u = y.x + c.neg_backlash;
    let w = y.x + c.backlash;
    return Forces(ph.kbar * select(zero, u, u > zero), ph.kbar * select(zero, w, w < zero));
}
