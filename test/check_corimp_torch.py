#!/usr/bin/env python3
"""CORIMP's training loop against PyTorch: the paper's loop written plainly in torch (Linear-ReLU x2 on
inputs and targets standardised per dim over the training rows, no bounds given so no clamp, Adam, Huber loss, minibatches in a shuffled order with a short last
batch, validation loss after every epoch, early stopping with patience, best weights restored), run from
corimp's initial weights, split and per-epoch shuffles, must give corimp's epoch losses (train and
validation, relative 1e-4), the epoch it keeps and the restored weights (within 1e-4).

Dropout is 0, the only departure from the paper's network, because torch cannot replay our dropout draws.
The sizes are small (hidden 64, batch 64) so that an epoch has several batches and the run stops early on
its patience, keeping an epoch before the last. The C++ side is bin/corimp_torch_fit."""
import sys

import numpy as np
import torch

from check_lib import Checklist
from torch_exchange import run_cpp_side, setup

TOLERANCE = 1e-4
ROWS, DIMS, MISSING = 600, 6, (1, 4)
SETTINGS = {"seed": 7, "hidden": 64, "batch": 64, "lr": 3e-3, "patience": 4, "max_epochs": 80}


def fixture(rng):
    """Actions in [-1, 1] whose dims 1 and 4 are noisy functions of the others; block mask on {1, 4}."""
    free = rng.uniform(-1, 1, (ROWS, DIMS))
    actions = free.copy()
    actions[:, 1] = np.tanh(1.5 * free[:, 0] * free[:, 2] + 0.3 * rng.standard_normal(ROWS))
    actions[:, 4] = np.clip(np.sin(2.0 * free[:, 3]) - 0.5 * free[:, 5] + 0.3 * rng.standard_normal(ROWS), -1, 1)
    mask = np.ones((ROWS, DIMS), dtype=np.float32)
    dropped = rng.random(ROWS) < 0.3
    mask[np.ix_(dropped, list(MISSING))] = 0
    actions[mask == 0] = 0.0
    return actions.astype(np.float32), mask


def torch_fit(ours, actions):
    """The paper's loop from corimp's start; returns per-epoch losses, the kept epoch and its weights."""
    inputs = [j for j in range(DIMS) if j not in MISSING]
    train = ours["split/train"].astype(int).ravel()
    validation = ours["split/validation"].astype(int).ravel()
    def standardised(columns):  # per dim over the training rows (population std), as corimp does
        values = actions[:, columns].astype(np.float64)
        mean, std = values[train].mean(axis=0), values[train].std(axis=0)
        return torch.from_numpy(((values - mean) / std).astype(np.float32))

    x, y = standardised(inputs), standardised(list(MISSING))
    train_x, train_y, val_x, val_y = x[train], y[train], x[validation], y[validation]
    layer_names = sorted({n.split("/")[1] for n in ours if n.startswith("init/")}, key=lambda n: int(n[5:]))
    linears = []
    for name in layer_names:
        weight = torch.from_numpy(ours[f"init/{name}/weight"].copy())
        layer = torch.nn.Linear(weight.shape[1], weight.shape[0])
        with torch.no_grad():
            layer.weight.copy_(weight)
            layer.bias.copy_(torch.from_numpy(ours[f"init/{name}/bias"].ravel().copy()))
        linears.append(layer)
    net = torch.nn.Sequential(linears[0], torch.nn.ReLU(), linears[1], torch.nn.ReLU(), linears[2])

    def forward(inp):
        return net(inp)

    adam = torch.optim.Adam(net.parameters(), lr=SETTINGS["lr"])
    huber = torch.nn.HuberLoss(delta=1.0)
    train_losses, val_losses, best_loss, best_epoch, best_state = [], [], float("inf"), 0, None
    for epoch in range(1, SETTINGS["max_epochs"] + 1):
        order = torch.from_numpy(ours[f"order/{epoch}"].astype(np.int64).ravel())
        loss_sum = 0.0
        for start in range(0, len(order), SETTINGS["batch"]):
            rows = order[start:start + SETTINGS["batch"]]
            loss = huber(forward(train_x[rows]), train_y[rows])
            adam.zero_grad()
            loss.backward()
            adam.step()
            loss_sum += len(rows) * loss.item()
        with torch.no_grad():
            val_loss = huber(forward(val_x), val_y).item()
        train_losses.append(loss_sum / len(order))
        val_losses.append(val_loss)
        if val_loss < best_loss:
            best_loss, best_epoch = val_loss, epoch
            best_state = [p.detach().clone() for p in net.parameters()]
        if epoch - best_epoch >= SETTINGS["patience"]:
            break
    return np.array(train_losses), np.array(val_losses), best_epoch, best_state, layer_names


def main():
    bin_dir, work = setup()
    rng = np.random.default_rng(11)
    actions, mask = fixture(rng)
    inputs = {"actions": actions, "mask": mask, **{k: float(v) for k, v in SETTINGS.items()}}
    ours = run_cpp_side(bin_dir, "corimp_torch_fit", work, inputs)
    train_losses, val_losses, best_epoch, best_state, layer_names = torch_fit(ours, actions)

    check = Checklist()
    mine_train, mine_val = ours["train_loss"].ravel(), ours["validation_loss"].ravel()
    epochs = len(val_losses)
    print(f"torch: {epochs} epochs, kept epoch {best_epoch}; corimp: {mine_val.size} epochs, "
          f"kept epoch {int(ours['best_epoch'][0, 0])}")
    if check(mine_val.size == epochs and int(ours["best_epoch"][0, 0]) == best_epoch,
             "corimp ran and kept the epochs torch did", show=False):
        for label, mine, theirs in (("train", mine_train, train_losses), ("validation", mine_val, val_losses)):
            error = float(np.max(np.abs(mine - theirs) / np.maximum(np.abs(theirs), 1e-12)))
            check(error <= TOLERANCE, f"{label} loss of every epoch: max relative |corimp - torch| = "
                  f"{error:.2e} (epoch 1 {theirs[0]:.6f}, last {theirs[-1]:.6f})")
    parameters = [(f"best/{name}/{kind}") for name in layer_names for kind in ("weight", "bias")]
    for name, expected in zip(parameters, best_state):
        expected = expected.numpy().reshape(ours[name].shape)
        error = float(np.max(np.abs(ours[name] - expected)))
        check(error <= TOLERANCE, f"restored {name:22s} max |corimp - torch| = {error:.2e}")
    check(1 < best_epoch < epochs, "the fixture stops early on a kept epoch before the last")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
