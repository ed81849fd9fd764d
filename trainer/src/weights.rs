//! Moving weights between a tch `VarStore` and `model.safetensors`.
use crate::net::{FUSED_BIAS, FUSED_BLOCKS, FUSED_WEIGHT};
use foresight_gnn::spec::VOCABULARY_TENSOR;
use foresight_gnn::{Architecture, GnnError, WeightFile};
use safetensors::tensor::{Dtype, TensorView};
use std::collections::{BTreeMap, HashMap};
use tch::{nn, Tensor};

/// The variable (or the view of a fused one) holding the exported tensor `name`.
fn variable(vars: &HashMap<String, Tensor>, name: &str) -> Tensor {
    let get = |n: &str| {
        vars.get(n)
            .unwrap_or_else(|| panic!("the network defines {n}"))
            .shallow_clone()
    };
    // `convs.{l}.lin_query.weight` → block 0 of `convs.{l}.lin_qkvs.weight`, etc.
    let parts: Vec<&str> = name.split('.').collect();
    if let [convs, l, lin, kind] = parts[..] {
        if let Some(block) = FUSED_BLOCKS.iter().position(|b| *b == lin) {
            let fused_name = if kind == "weight" {
                FUSED_WEIGHT
            } else {
                FUSED_BIAS
            };
            let fused = get(&format!("{convs}.{l}.{fused_name}"));
            let rows = fused.size()[0] / 4;
            return fused.narrow(0, block as i64 * rows, rows);
        }
    }
    get(name)
}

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
        let t = variable(&vars, &name);
        let got: Vec<usize> = t.size().iter().map(|&d| d as usize).collect();
        assert_eq!(got, shape, "{name}");
        let bytes = values(&t).iter().flat_map(|v| v.to_le_bytes()).collect();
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
        let mut var = variable(&vars, &name);
        let dims: Vec<i64> = shape.iter().map(|&d| d as i64).collect();
        let src = Tensor::from_slice(&v)
            .view(dims.as_slice())
            .to(var.device());
        tch::no_grad(|| var.copy_(&src));
    }
    file.take(VOCABULARY_TENSOR, &[words, dim])
}
