//! Moving weights between a tch `VarStore` and `model.safetensors`.
use foresight_gnn::spec::VOCABULARY_TENSOR;
use foresight_gnn::{Architecture, GnnError, WeightFile};
use safetensors::tensor::{Dtype, TensorView};
use std::collections::BTreeMap;
use tch::{nn, Tensor};

fn values(t: &Tensor) -> Vec<f32> {
    Vec::<f32>::try_from(
        &t.to(tch::Device::Cpu)
            .to_kind(tch::Kind::Float)
            .flatten(0, -1),
    )
    .expect("a float tensor converts")
}

/// The safetensors bytes of every variable named in `arch` plus the vocabulary embeddings
/// (`[words, dim]`, row-major).
pub fn serialize(
    vs: &nn::VarStore,
    arch: &Architecture,
    vocabulary: &[f32],
    words: usize,
    dim: usize,
) -> Vec<u8> {
    let vars = vs.variables();
    let mut data: BTreeMap<String, (Vec<usize>, Vec<u8>)> = BTreeMap::new();
    for (name, shape) in arch.tensor_shapes() {
        let t = vars
            .get(&name)
            .unwrap_or_else(|| panic!("the network defines {name}"));
        let got: Vec<usize> = t.size().iter().map(|&d| d as usize).collect();
        assert_eq!(got, shape, "{name}");
        let bytes = values(t).iter().flat_map(|v| v.to_le_bytes()).collect();
        data.insert(name, (shape, bytes));
    }
    data.insert(
        VOCABULARY_TENSOR.into(),
        (
            vec![words, dim],
            vocabulary.iter().flat_map(|v| v.to_le_bytes()).collect(),
        ),
    );
    let views: Vec<(String, TensorView)> = data
        .iter()
        .map(|(n, (s, b))| {
            (
                n.clone(),
                TensorView::new(Dtype::F32, s.clone(), b).expect("sizes agree"),
            )
        })
        .collect();
    safetensors::tensor::serialize(views, None).expect("serialisable tensors")
}

/// Copies every network tensor of `file` into the matching variable of `vs` (shapes checked
/// against `arch`); returns the vocabulary embeddings the file holds.
pub fn load_into(
    vs: &mut nn::VarStore,
    arch: &Architecture,
    file: &mut WeightFile,
    words: usize,
    dim: usize,
) -> Result<Vec<f32>, GnnError> {
    let vars = vs.variables();
    for (name, shape) in arch.tensor_shapes() {
        let v = file.take(&name, &shape)?;
        let mut var = vars
            .get(&name)
            .unwrap_or_else(|| panic!("the network defines {name}"))
            .shallow_clone();
        let dims: Vec<i64> = shape.iter().map(|&d| d as i64).collect();
        let src = Tensor::from_slice(&v)
            .view(dims.as_slice())
            .to(var.device());
        tch::no_grad(|| var.copy_(&src));
    }
    file.take(VOCABULARY_TENSOR, &[words, dim])
}
