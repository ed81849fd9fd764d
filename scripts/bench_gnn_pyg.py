"""PyTorch Geometric baseline for scripts/bench-gnn.sh: the same architecture (TransformerConv
with edge_dim 1, BatchNorm, LeakyReLU 0.1, mean+add pool, Linear) trained with Adagrad and
MAE on the graphs bench_gnn exported, on the same number of threads. Prints one JSON object.

usage: bench_gnn_pyg.py GRAPHS.safetensors HIDDEN THREADS STEPS
"""
import json
import sys
import time

import torch
import torch.nn.functional as F
from safetensors.numpy import load_file
from torch_geometric.data import Data
from torch_geometric.loader import DataLoader
from torch_geometric.nn import TransformerConv, global_add_pool, global_mean_pool


class Net(torch.nn.Module):
    def __init__(self, inputs, hidden):
        super().__init__()
        dims = [inputs] + hidden
        self.convs = torch.nn.ModuleList(
            TransformerConv(i, o, heads=1, edge_dim=1) for i, o in zip(dims, dims[1:])
        )
        self.norms = torch.nn.ModuleList(torch.nn.BatchNorm1d(o) for o in hidden)
        self.lin = torch.nn.Linear(2 * hidden[-1], 1)

    def forward(self, d):
        x = d.x
        for conv, norm in zip(self.convs, self.norms):
            x = F.leaky_relu(norm(conv(x, d.edge_index, d.edge_attr)), 0.1)
        x = torch.cat([global_mean_pool(x, d.batch), global_add_pool(x, d.batch)], 1)
        return self.lin(x).squeeze(-1)


def main():
    path, hidden, threads, steps = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    hidden = [int(h) for h in hidden.split(",")]
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    t = {k: torch.from_numpy(v) for k, v in load_file(path).items()}
    graphs = []
    for g in range(len(t["y"])):
        n0, n1 = int(t["node_ptr"][g]), int(t["node_ptr"][g + 1])
        e0, e1 = int(t["edge_ptr"][g]), int(t["edge_ptr"][g + 1])
        flat = t["edges"][2 * e0 : 2 * e1]
        m = e1 - e0
        graphs.append(
            Data(
                x=t["x"][n0:n1],
                edge_index=torch.stack([flat[:m], flat[m:]]),
                edge_attr=t["edge_attr"][e0:e1].unsqueeze(-1),
                y=t["y"][g : g + 1],
            )
        )
    model = Net(t["x"].shape[1], hidden)
    opt = torch.optim.Adagrad(model.parameters(), lr=0.02)
    loader = DataLoader(graphs, batch_size=8, shuffle=False)
    batches = list(loader)

    def step(b):
        opt.zero_grad()
        loss = (model(b) - b.y).abs().mean()
        loss.backward()
        opt.step()

    model.train()
    for b in batches[:5]:
        step(b)
    start = time.perf_counter()
    trained = 0
    i = 0
    # Collation is part of training: iterate the loader as a training loop does.
    while i < steps:
        for b in loader:
            if i == steps:
                break
            step(b)
            trained += b.num_graphs
            i += 1
    train_gps = trained / (time.perf_counter() - start)

    model.eval()
    rounds = []
    with torch.no_grad():
        for _ in range(5):
            start = time.perf_counter()
            for b in loader:
                model(b)
            rounds.append(len(graphs) / (time.perf_counter() - start))
        rounds.sort()
        single = []
        for g in graphs[:100]:
            b = next(iter(DataLoader([g], batch_size=1)))
            start = time.perf_counter()
            model(b)
            single.append((time.perf_counter() - start) * 1e3)
        single.sort()
    print(
        json.dumps(
            {
                "train_graphs_per_s": train_gps,
                "infer_graphs_per_s": rounds[len(rounds) // 2],
                "single_ms": single[len(single) // 2],
            }
        )
    )


if __name__ == "__main__":
    main()
