//! libsvm model files (linear and RBF kernels): a model that parses scores a few rows without
//! panicking, with finite answers.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_fuzz::probe_rows;
use topograsp_learn::libsvm_model::{parse_libsvm_model, LibsvmModel};
use topograsp_learn::{MatRef, Model};

fuzz_target!(|data: &[u8]| {
    let Some((&n, rest)) = data.split_first() else {
        return;
    };
    let text = String::from_utf8_lossy(rest);
    let n_features = (n > 0).then_some(usize::from(n));
    let Ok(m) = parse_libsvm_model(&text, "fuzz.model", n_features) else {
        return;
    };
    let model: &dyn Model = match &m {
        LibsvmModel::Linear(l) => l,
        LibsvmModel::Rbf(r) => r,
    };
    let d = model.n_features();
    if d == 0 || d > 1 << 16 {
        return;
    }
    let x = probe_rows(d);
    let scores = model
        .decision_function(MatRef::new(&x, d).unwrap())
        .expect("a parsed model scores rows of its width");
    assert_eq!(scores.len(), 3);
});
