// The linear mesh oscillator (the study's model without backlash), mirroring
// `crate::dynamics::model::linear` operation for operation:
//   x' = v,  v' = madd(-kbar, x, madd(-(2 xi), v, F_m + f_h w^2 cos))
// tangent: dx' = dv, dv' = madd(-kbar, dx, -(2 xi) dv).
// `S`, `Consts` and `Phase` are generated from the Rust model's field lists
// (`backend::gpu::layout`); this part holds only the physics.

// The tangent reuses nothing from a stage (the Rust model's `Aux` is `()`).
alias Aux = V;

struct Stage {
    k: S,
    aux: Aux,
}

fn rhs(c: Consts, ph: Phase, y: S) -> Stage {
    let g = madd(c.fh_w2, ph.cos, c.load);
    let a = madd(-ph.kbar, y.x, madd(c.neg_two_xi, y.v, g));
    return Stage(S(y.v, a), V(0.0));
}

fn tangent(c: Consts, ph: Phase, aux: Aux, d: S) -> S {
    return S(d.v, madd(-ph.kbar, d.x, c.neg_two_xi * d.v));
}

// The spring force at y (`LinearModel::contact_forces`): kbar max(x, 0), kbar min(x, 0).
fn contact(c: Consts, ph: Phase, y: S) -> Forces {
    let zero = V(0.0);
    return Forces(ph.kbar * select(zero, y.x, y.x > zero), ph.kbar * select(zero, y.x, y.x < zero));
}
