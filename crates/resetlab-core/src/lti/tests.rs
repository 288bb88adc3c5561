use super::*;

#[test]
fn small_orders_in_closed_form_match_the_lu() {
    // Orders 1 and 2 skip the LU: a stiff 2-state block (poles near −0.1 and −1e5, coupled)
    // and a lightly damped one must agree with the general solve.
    let cases = [
        StateSpace::new(
            DMatrix::from_row_slice(2, 2, &[-0.1, 3e4, -2e-3, -1e5]),
            DVector::from_column_slice(&[1.0, -2.0]),
            RowDVector::from_row_slice(&[0.7, 1e3]),
            0.2,
        )
        .unwrap(),
        StateSpace::from_num_den(&[30380.0], &[1.0, 0.7413, 243.3]).unwrap(),
        StateSpace::lead_lag(10.0, 1000.0).unwrap(),
    ];
    for sys in &cases {
        for w in [1e-3, 0.1, 15.6, 1e3, 1e5, 1e8] {
            let s = Complex64::new(0.0, w);
            let lu = dot_real_row(&sys.c, &resolvent_apply(&sys.a, s, &sys.b).unwrap()) + sys.d;
            assert!(
                close(sys.eval(s), lu, 1e-12),
                "ω = {w}: {} vs {lu}",
                sys.eval(s)
            );
        }
    }
}

#[test]
fn hessenberg_resolvent_matches_dense_lu() {
    // A non-normal 12-state matrix with spread scales; the independent truth is the dense LU.
    let n = 12;
    let a = DMatrix::from_fn(n, n, |i, j| {
        let x = ((i * 7 + j * 13) % 11) as f64 - 5.0;
        if i == j {
            -(10f64.powi(i as i32 % 5)) + x
        } else {
            x * 10f64.powi((i as i32 - j as i32) % 3)
        }
    });
    let v = DVector::from_fn(n, |i, _| (i as f64 * 0.7).sin() + 0.1);
    let r = HessenbergResolvent::new(&a);
    let vh = r.project(&v);
    for w in [1e-3, 0.37, 5.0, 123.0, 1e5] {
        let s = Complex64::new(0.0, w);
        let fast = r.apply(s, &vh).unwrap();
        let dense = resolvent_apply(&a, s, &v).unwrap();
        let err = (&fast - &dense).norm() / dense.norm();
        assert!(err < 1e-11, "ω = {w}: relative error {err:e}");
    }
}

fn close(a: Complex64, b: Complex64, tol: f64) -> bool {
    (a - b).norm() <= tol * b.norm().max(1e-300)
}

#[test]
fn blocks_match_their_transfer_functions() {
    let s = Complex64::new(0.0, 37.0);
    let one = Complex64::new(1.0, 0.0);
    let ll = StateSpace::lead_lag(10.0, 1000.0).unwrap();
    assert!(close(
        ll.eval(s),
        (s / 10.0 + one) / (s / 1000.0 + one),
        1e-13
    ));
    let pi = StateSpace::pi(2.0, 15.0).unwrap();
    assert!(close(pi.eval(s), 2.0 * (one + 15.0 / s), 1e-13));
    let lp = StateSpace::low_pass2(50.0).unwrap();
    let expect = one / ((s / 50.0) * (s / 50.0) + 2.0 * s / 50.0 + one);
    assert!(close(lp.eval(s), expect, 1e-13));
    let g = StateSpace::from_num_den(&[3.038e4], &[1.0, 0.7413, 243.3]).unwrap();
    let expect = 3.038e4 / (s * s + 0.7413 * s + 243.3);
    assert!(close(g.eval(s), expect, 1e-13));
    let g2 = StateSpace::from_num_den(&[2.0, 3.0, 4.0], &[5.0, 6.0, 7.0]).unwrap();
    let expect = (2.0 * s * s + 3.0 * s + 4.0) / (5.0 * s * s + 6.0 * s + 7.0);
    assert!(close(g2.eval(s), expect, 1e-13));
}

#[test]
fn series_and_parallel_multiply_and_add() {
    let s = Complex64::new(0.3, 5.0);
    let g1 = StateSpace::lead_lag(3.0, 40.0).unwrap();
    let g2 = StateSpace::low_pass2(7.0).unwrap();
    assert!(close(g1.then(&g2).eval(s), g1.eval(s) * g2.eval(s), 1e-13));
    assert!(close(g1.plus(&g2).eval(s), g1.eval(s) + g2.eval(s), 1e-13));
    let ch = StateSpace::chain(&[g1.clone(), g2.clone(), g1.clone()]);
    assert!(close(
        ch.eval(s),
        g1.eval(s) * g2.eval(s) * g1.eval(s),
        1e-13
    ));
}

#[test]
fn bad_blocks_are_rejected() {
    assert!(StateSpace::lead_lag(-1.0, 2.0).is_err());
    assert!(StateSpace::pi(1.0, f64::NAN).is_err());
    assert!(StateSpace::low_pass2(0.0).is_err());
    assert!(StateSpace::from_num_den(&[1.0, 2.0, 3.0], &[1.0, 2.0]).is_err());
    assert!(StateSpace::from_num_den(&[1.0], &[0.0, 0.0]).is_err());
    assert!(StateSpace::new(
        DMatrix::zeros(2, 3),
        DVector::zeros(2),
        RowDVector::zeros(2),
        0.0
    )
    .is_err());
}

#[test]
fn hurwitz_check() {
    let g = StateSpace::from_num_den(&[1.0], &[1.0, 0.7413, 243.3]).unwrap();
    assert!(g.is_hurwitz().unwrap());
    let u = StateSpace::from_num_den(&[1.0], &[1.0, -0.1, 4.0]).unwrap();
    assert!(!u.is_hurwitz().unwrap());
}

/// A = S Λ S⁻¹ with Λ block diagonal (two complex pairs a ± jb as rotation-scaling blocks, three
/// real eigenvalues over six decades) and S a fixed, well-conditioned mixing: the eigenvalues are
/// known, and each returned pair must satisfy A v = μ v.
#[test]
fn eigenvectors_of_a_mixed_matrix_are_eigenpairs_with_the_known_eigenvalues() {
    let blocks: [(f64, f64); 2] = [(-0.3, 40.0), (-2e3, 5e3)];
    let reals = [-1e-2, -7.0, -3e4];
    let n = 7;
    let mut lam = DMatrix::<f64>::zeros(n, n);
    for (k, &(a, b)) in blocks.iter().enumerate() {
        let i = 2 * k;
        lam[(i, i)] = a;
        lam[(i + 1, i + 1)] = a;
        lam[(i, i + 1)] = b;
        lam[(i + 1, i)] = -b;
    }
    for (k, &r) in reals.iter().enumerate() {
        lam[(4 + k, 4 + k)] = r;
    }
    let s = DMatrix::from_fn(n, n, |i, j| {
        if i == j {
            2.0
        } else {
            ((3 * i + 5 * j) % 7) as f64 / 7.0 - 0.5
        }
    });
    let a = &s * lam * s.clone().try_inverse().unwrap();
    let (mu, v) = eigenvectors(&a).unwrap();
    let mut known: Vec<Complex64> = reals.iter().map(|&r| Complex64::new(r, 0.0)).collect();
    for &(a, b) in &blocks {
        known.push(Complex64::new(a, b));
        known.push(Complex64::new(a, -b));
    }
    let ac = a.map(|x| Complex64::new(x, 0.0));
    for (k, &m) in mu.iter().enumerate() {
        let near = known
            .iter()
            .map(|z| (z - m).norm() / z.norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 1e-11,
            "μ = {m} is none of the eigenvalues ({near:e})"
        );
        let x = v.column(k);
        assert!((x.norm() - 1.0).abs() < 1e-14);
        let resid = (&ac * x - x * m).norm();
        assert!(resid < 1e-13 * a.norm(), "μ = {m}: residual {resid:e}");
        if m.im == 0.0 {
            assert!(
                x.iter().all(|z| z.im == 0.0),
                "a real eigenvalue's vector is real"
            );
        }
    }
    // Pairs come as conjugates, vectors too (T and Q are real).
    for k in 0..n - 1 {
        if mu[k].im > 0.0 {
            assert_eq!(mu[k + 1], mu[k].conj());
            assert!((0..n).all(|p| v[(p, k + 1)] == v[(p, k)].conj()));
        }
    }
    // All seven, each once.
    let mut hit = vec![false; known.len()];
    for m in &mu {
        let j = (0..known.len())
            .min_by(|&i, &j| (known[i] - m).norm().total_cmp(&(known[j] - m).norm()))
            .unwrap();
        hit[j] = true;
    }
    assert!(hit.iter().all(|&h| h));
}

/// The 65-state element of a CRONE-64 FOSRE (poles over four decades and a lightly damped
/// pair): every eigenpair to 10⁻¹²‖A‖ and V well conditioned, so the modal HOSIDF applies.
#[test]
fn eigenvectors_of_a_crone_64_element() {
    let mut d = crate::presets::preset("fig-fosre").unwrap();
    if let Some(crate::design::ElementSpec::Fosre { crone_n, .. }) = d.element.as_mut() {
        *crone_n = Some(64);
    }
    let el = d.build().unwrap().element.unwrap();
    let a = &el.sys.a;
    assert_eq!(a.nrows(), 65);
    let (mu, v) = eigenvectors(a).unwrap();
    let ac = a.map(|x| Complex64::new(x, 0.0));
    let av = &ac * &v;
    for (k, &m) in mu.iter().enumerate() {
        let resid = (av.column(k) - v.column(k) * m).norm();
        assert!(resid < 1e-12 * a.norm(), "μ = {m}: residual {resid:e}");
    }
    let vinv = v.clone().try_inverse().unwrap();
    assert!(v.norm() * vinv.norm() < 1e6);
}
