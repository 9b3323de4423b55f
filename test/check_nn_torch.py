#!/usr/bin/env python3
"""corimp::nn against PyTorch: three Adam steps (with and without weight decay) and two full training
steps (forward, Huber or MSE loss, backward, Adam) of a fixed Linear-ReLU-Linear-Tanh-Linear-Clamp
network must give torch's numbers within 1e-5. The C++ side is bin/nn_torch_step."""
import sys

import numpy as np
import torch

from check_lib import Checklist
from torch_exchange import paired_arrays, run_cpp_side, setup

TOLERANCE = 1e-5



def main():
    bin_dir, work = setup()

    net = torch.nn.Sequential(torch.nn.Linear(5, 16), torch.nn.ReLU(), torch.nn.Linear(16, 12), torch.nn.Tanh(),
                              torch.nn.Linear(12, 3))
    with torch.no_grad():
        net[4].bias.copy_(torch.tensor([0.9, -0.9, 0.0]))  # some outputs start beyond the clamp
    low, high = -0.8, 0.8
    x = torch.randn(32, 5)
    y = torch.randn(32, 3)  # about a third of |prediction - y| exceed the Huber delta of 1
    inputs = {"x": x, "y": y, "lr": 1e-3, "huber_delta": 1.0, "clamp_low": low, "clamp_high": high}
    linears = [net[0], net[2], net[4]]
    for k, layer in enumerate(linears):
        inputs[f"layer{k}/weight"] = layer.weight.detach().numpy()
        inputs[f"layer{k}/bias"] = layer.bias.detach().numpy()
    adam_param = torch.randn(4, 6)
    adam_grads = [torch.randn(4, 6) * scale for scale in (1.0, 0.01, 3.0)]
    inputs.update({"adam/param": adam_param, "adam/lr": 1e-2, "adam/weight_decay": 0.1})
    inputs.update({f"adam/grad{i}": g for i, g in enumerate(adam_grads)})
    ours = run_cpp_side(bin_dir, "nn_torch_step", work, inputs)

    expected = {}
    for variant, decay in (("plain", 0.0), ("decay", 0.1)):
        param = adam_param.clone().requires_grad_(True)
        optimiser = torch.optim.Adam([param], lr=1e-2, weight_decay=decay)
        for step, grad in enumerate(adam_grads):
            param.grad = grad.clone()
            optimiser.step()
            expected[f"adam_{variant}/param{step}"] = param.detach().numpy().copy()

    initial = {k: v.detach().clone() for k, v in net.state_dict().items()}
    for loss_name, loss_function in (("huber", lambda p, t: torch.nn.functional.huber_loss(p, t, delta=1.0)),
                                     ("mse", torch.nn.functional.mse_loss)):
        net.load_state_dict(initial)
        optimiser = torch.optim.Adam(net.parameters(), lr=1e-3)
        for step in range(2):
            prefix = f"{loss_name}/step{step}/"
            inp = x.clone().requires_grad_(True)
            output = torch.clamp(net(inp), low, high)
            loss = loss_function(output, y)
            optimiser.zero_grad()
            loss.backward()
            expected[prefix + "output"] = output.detach().numpy()
            expected[prefix + "loss"] = loss.item()
            expected[prefix + "input_grad"] = inp.grad.numpy()
            for i, parameter in enumerate(net.parameters()):
                expected[prefix + f"grad{i}"] = parameter.grad.numpy().copy()
            optimiser.step()
            for k, layer in enumerate(linears):
                expected[prefix + f"updated/layer{k}/weight"] = layer.weight.detach().numpy().copy()
                expected[prefix + f"updated/layer{k}/bias"] = layer.bias.detach().numpy().copy()

    check = Checklist()
    for name, mine, value in paired_arrays(expected, ours, "nn_torch_step", check):
        error = float(np.max(np.abs(mine - value)))
        check(error <= TOLERANCE, f"{name:32s} max |corimp - torch| = {error:.2e}")
    clamped = float(np.mean(np.abs(expected["huber/step0/output"]) >= high))
    huber_linear = float(np.mean(np.abs(expected["huber/step0/output"] - y.numpy()) > 1.0))
    print(f"clamped outputs {clamped:.2f}, Huber entries in the linear regime {huber_linear:.2f}")
    check(clamped > 0.0 and huber_linear > 0.0, "the fixture exercises the clamp and both Huber branches")
    print(f"{len(expected) - len(check.failed)}/{len(expected)} arrays match torch within {TOLERANCE}")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
