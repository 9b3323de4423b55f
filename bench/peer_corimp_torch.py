#!/usr/bin/env python3
"""PyTorch peer of bench_corimp_train: the same CORIMP training steps (4 -> 1024 -> 1024 -> 2, ReLU,
Dropout 0.1, Clamp, Huber delta 1, Adam lr 1e-4, batch 1024, a shuffled DataLoader-style epoch) on CPU.
Prints one JSON line: rows/s and the thread settings used. Run it with OPENBLAS_NUM_THREADS set by the
caller; it sets torch's own intra-op threads with --torch-threads."""
import argparse
import json
import time

import torch


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--rows", type=int, default=16384, help="training rows per epoch")
    parser.add_argument("--epochs", type=int, default=2)
    parser.add_argument("--hidden", type=int, default=1024)
    parser.add_argument("--torch-threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    torch.manual_seed(0)

    inputs, outputs, batch = 4, 2, 1024
    x = torch.rand(args.rows, inputs) * 2 - 1
    y = torch.clamp(torch.sin(3 * x[:, :outputs]) * x[:, outputs:], -1, 1)
    net = torch.nn.Sequential(torch.nn.Linear(inputs, args.hidden), torch.nn.ReLU(), torch.nn.Dropout(0.1),
                              torch.nn.Linear(args.hidden, args.hidden), torch.nn.ReLU(), torch.nn.Dropout(0.1),
                              torch.nn.Linear(args.hidden, outputs))
    optimiser = torch.optim.Adam(net.parameters(), lr=1e-4)
    loss_function = torch.nn.HuberLoss(delta=1.0)
    net.train()

    def epoch():
        order = torch.randperm(args.rows)
        for start in range(0, args.rows, batch):
            index = order[start:start + batch]
            prediction = torch.clamp(net(x[index]), -1.0, 1.0)
            loss = loss_function(prediction, y[index])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()

    epoch()  # warm-up: allocator, first-touch pages, BLAS thread start
    start = time.perf_counter()
    for _ in range(args.epochs):
        epoch()
    seconds = time.perf_counter() - start
    print(json.dumps({"rows_per_second": args.rows * args.epochs / seconds, "seconds": seconds,
                      "torch_threads": torch.get_num_threads(), "torch": torch.__version__}))


if __name__ == "__main__":
    main()
