//! Inputs `cargo xtask stress` found breaking fracal, each now a typed error that leaves its
//! object as it was.

use fracal::{
    Backend, CaputoFde, ContinuousOperator, FracalError, Method, Operation, OperatorSpec, Representation,
    StreamingOperator,
};

#[test]
fn weights_that_overflow_are_an_error_not_inf() {
    // Case fracal/147 of seed 2018: w_0 … w_1000 of order −44105 overflow f64.
    assert!(matches!(fracal::gl_weight(-44105.38, 1000), Err(FracalError::NotComputable { .. })));
    let mut w = vec![0.0; 800];
    assert!(matches!(fracal::gl_weights(-2491.48, &mut w), Err(FracalError::NotComputable { .. })));
    // Ordinary orders are unaffected.
    assert!(fracal::gl_weight(-0.5, 1000).unwrap().is_finite());
}

#[test]
fn an_output_that_overflows_reverts_the_step() {
    // Case fracal/60: an integral of order 1e20 with h = f64::MAX gave −inf as a success.
    let mut op = OperatorSpec::new(Operation::Integral(0.5), 1e6, 1)
        .with_method(Method::GrunwaldLetnikov)
        .with_backend(Backend::Full { capacity: 10 })
        .build()
        .unwrap();
    let mut y = [0.0];
    op.step(&[1.0], &mut y).unwrap();
    let (len, mut before, mut after) = (op.len(), vec![0.0; op.state_len()], vec![0.0; op.state_len()]);
    op.read_state(&mut before);
    // Finite but extreme: the sum overflows.
    match op.step(&[f64::MAX], &mut y) {
        Err(FracalError::NonFiniteOutput { sample: 1, channel: 0, .. }) => {}
        other => panic!("expected an overflow error, got {other:?}"),
    }
    op.read_state(&mut after);
    assert_eq!(op.len(), len);
    assert_eq!(
        before.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        after.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    op.step(&[2.0], &mut y).unwrap();
    assert!(y[0].is_finite());
}

#[test]
fn an_fde_step_that_overflows_leaves_the_solver_as_it_was() {
    // Case fracal/888: a right-hand side that jumps to 1e308 gave y = inf as a success.
    let mut calls = 0;
    let rhs = move |_t: f64, _y: &[f64], dy: &mut [f64]| {
        calls += 1;
        dy[0] = if calls == 3 { f64::MAX } else { 1.0 };
    };
    let mut fde = CaputoFde::new(0.5, 100.0, &[1.0], Backend::Full { capacity: 100 }, rhs).unwrap();
    let y1 = fde.step().unwrap()[0];
    let (t1, y_before) = (fde.t(), fde.y().to_vec());
    assert!(fde.step().is_err());
    assert_eq!(fde.t(), t1);
    assert_eq!(fde.y(), &y_before[..]);
    assert!(y1.is_finite());
}

#[test]
fn continuous_operators_check_their_slices() {
    // Cases fracal/672, 735, …: `decay_rates` panicked (copy_from_slice) on a wrong length.
    let op = ContinuousOperator::new(Operation::Integral(0.5), Representation::DIFFUSIVE_DEFAULT).unwrap();
    let n = op.states();
    let (mut short, mut w) = (vec![0.0; n - 1], vec![0.0; n]);
    let mismatch = |r: fracal::Result<()>| matches!(r, Err(FracalError::ChannelMismatch { expected, got }) if expected == n && got == n - 1);
    assert!(mismatch(op.decay_rates(&mut short)));
    assert!(mismatch(op.initial_states(1.0, &mut short)));
    assert!(mismatch(op.derivative(&w, 1.0, 0.0, &mut short)));
    assert!(mismatch(op.output(&short, 1.0, 0.0).map(drop)));
    op.initial_states(1.0, &mut w).unwrap();
    assert!(op.output(&w, 1.0, 0.0).unwrap().is_finite());
}
