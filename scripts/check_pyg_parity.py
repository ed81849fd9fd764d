"""Loads a foresight model.safetensors into PyTorch Geometric's TransformerConv network (the
benchmark's Net) and compares its outputs with our native estimator's on exported graphs.

usage: check_pyg_parity.py MODEL_DIR GRAPHS.safetensors
"""
import json
import sys

import torch
from safetensors.torch import load_file

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bench_gnn_pyg import Net  # noqa: E402
from torch_geometric.data import Batch, Data  # noqa: E402


def main():
    model_dir, graphs = sys.argv[1], sys.argv[2]
    spec = json.load(open(f"{model_dir}/model.json"))
    weights = load_file(f"{model_dir}/model.safetensors")
    weights.pop("vocabulary.embeddings")
    net = Net(spec["architecture"]["input_dim"], spec["architecture"]["hidden"])
    missing, unexpected = net.load_state_dict(weights, strict=False)
    assert not unexpected, unexpected
    assert all(k.endswith("num_batches_tracked") for k in missing), missing
    net.eval()
    t = load_file(graphs)
    data = []
    for g in range(len(t["y"])):
        n0, n1 = int(t["node_ptr"][g]), int(t["node_ptr"][g + 1])
        e0, e1 = int(t["edge_ptr"][g]), int(t["edge_ptr"][g + 1])
        flat, m = t["edges"][2 * e0 : 2 * e1], e1 - e0
        data.append(Data(x=t["x"][n0:n1], edge_index=torch.stack([flat[:m], flat[m:]]),
                         edge_attr=t["edge_attr"][e0:e1].unsqueeze(-1)))
    with torch.no_grad():
        pyg = net(Batch.from_data_list(data))
    ours = t["y"]
    diff = (pyg - ours).abs()
    # Relative to the output's scale (outputs are standardised labels, often near 0).
    scaled = (diff / ours.abs().clamp_min(1.0)).max().item()
    print(json.dumps({"graphs": len(data), "max_abs_difference": diff.max().item(),
                      "max_difference_over_max_1_abs": scaled,
                      "output_range": [ours.min().item(), ours.max().item()]}))
    sys.exit(0 if scaled <= 1e-4 else 1)


if __name__ == "__main__":
    main()
