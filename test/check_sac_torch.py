#!/usr/bin/env python3
"""corimp::Sac against PyTorch: two SAC updates written as rlkit's SACTrainer (compute_loss, then
alpha, policy, qf1, qf2 Adam steps, then Polyak targets) from identical networks, batch and Gaussian
noise must give the same losses, gradients and updated parameters within 1e-5 (gradients relative
to max(1, |g|)). Some log-std head outputs start above the clamp so its zero-gradient branch is
exercised. The C++ side is bin/sac_torch_step."""
import sys

import numpy as np
import torch

from check_lib import Checklist
from torch_exchange import paired_arrays, run_cpp_side, setup
from torch_models import LOG_STD_MAX, TanhGaussianActor, mlp

TOLERANCE = 1e-5
S, A, H, B = 5, 3, 32, 64


def linears(module):
    return [m for m in module.modules() if isinstance(m, torch.nn.Linear)]


def export(prefix, module, arrays):
    for k, layer in enumerate(linears(module)):
        arrays[f"{prefix}layer{k}/weight"] = layer.weight.detach().numpy().copy()
        arrays[f"{prefix}layer{k}/bias"] = layer.bias.detach().numpy().copy()


def export_all(actor, qfs, log_alpha, prefix, arrays):
    export(prefix + "actor/trunk/", actor.trunk, arrays)
    export(prefix + "actor/mean/", actor.mean, arrays)
    export(prefix + "actor/log_std/", actor.log_std, arrays)
    for name, q in qfs.items():
        export(prefix + name + "/", q, arrays)
    arrays[prefix + "log_alpha"] = log_alpha.detach().numpy().reshape(1, 1).copy()


def main():
    bin_dir, work = setup()

    actor = TanhGaussianActor(S, A, H)
    with torch.no_grad():
        actor.log_std.bias.copy_(torch.tensor([2.6, 0.0, -0.5]))  # dim 0 mostly beyond LOG_STD_MAX
    qfs = {name: mlp([S + A, H, H, 1], final_relu=False) for name in ("qf1", "qf2")}
    for name in ("qf1", "qf2"):
        qfs["target_" + name] = mlp([S + A, H, H, 1], final_relu=False)
        qfs["target_" + name].load_state_dict(qfs[name].state_dict())
        with torch.no_grad():  # targets a little off the online nets, as they are after some updates
            for p in qfs["target_" + name].parameters():
                p.add_(0.01 * torch.randn_like(p))
    log_alpha = torch.tensor([0.3], requires_grad=True)
    target_entropy = -float(A)
    batch = {"states": torch.randn(B, S), "actions": torch.rand(B, A) * 1.98 - 0.99, "rewards": torch.randn(B, 1),
             "next_states": torch.randn(B, S), "dones": (torch.rand(B, 1) < 0.2).float()}
    noises = [(torch.randn(B, A), torch.randn(B, A)) for _ in range(2)]

    inputs = {"state_dim": S, "action_dim": A, "hidden": H}
    export_all(actor, qfs, log_alpha, "", inputs)
    inputs.update({f"batch/{k}": v.numpy() for k, v in batch.items()})
    for step, (noise, next_noise) in enumerate(noises):
        inputs[f"step{step}/noise"] = noise.numpy()
        inputs[f"step{step}/next_noise"] = next_noise.numpy()
    ours = run_cpp_side(bin_dir, "sac_torch_step", work, inputs)

    lr, gamma, tau = 3e-4, 0.99, 5e-3
    alpha_optimizer = torch.optim.Adam([log_alpha], lr=lr)
    policy_optimizer = torch.optim.Adam(actor.parameters(), lr=lr)
    qf1_optimizer = torch.optim.Adam(qfs["qf1"].parameters(), lr=lr)
    qf2_optimizer = torch.optim.Adam(qfs["qf2"].parameters(), lr=lr)
    qf1, qf2, target_qf1, target_qf2 = qfs["qf1"], qfs["qf2"], qfs["target_qf1"], qfs["target_qf2"]
    obs, actions, rewards = batch["states"], batch["actions"], batch["rewards"]
    next_obs, terminals = batch["next_states"], batch["dones"]

    expected = {}
    for step, (noise, next_noise) in enumerate(noises):
        prefix = f"step{step}/"
        # rlkit SACTrainer.compute_loss
        new_obs_actions, log_pi = actor.rsample_and_logprob(obs, noise)
        alpha_loss = -(log_alpha * (log_pi + target_entropy).detach()).mean()
        alpha = log_alpha.exp()
        q_new_actions = torch.min(qf1(torch.cat([obs, new_obs_actions], 1)), qf2(torch.cat([obs, new_obs_actions], 1)))
        policy_loss = (alpha * log_pi - q_new_actions).mean()
        q1_pred = qf1(torch.cat([obs, actions], 1))
        q2_pred = qf2(torch.cat([obs, actions], 1))
        new_next_actions, new_log_pi = actor.rsample_and_logprob(next_obs, next_noise)
        next_input = torch.cat([next_obs, new_next_actions], 1)
        target_q_values = torch.min(target_qf1(next_input), target_qf2(next_input)) - alpha * new_log_pi
        q_target = 1.0 * rewards + (1.0 - terminals) * gamma * target_q_values
        qf1_loss = torch.nn.functional.mse_loss(q1_pred, q_target.detach())
        qf2_loss = torch.nn.functional.mse_loss(q2_pred, q_target.detach())
        # rlkit SACTrainer.train_from_torch
        alpha_optimizer.zero_grad()
        alpha_loss.backward()
        alpha_optimizer.step()
        policy_optimizer.zero_grad()
        policy_loss.backward()
        policy_optimizer.step()
        qf1_optimizer.zero_grad()
        qf1_loss.backward()
        qf1_optimizer.step()
        qf2_optimizer.zero_grad()
        qf2_loss.backward()
        qf2_optimizer.step()
        with torch.no_grad():
            for target, source in ((target_qf1, qf1), (target_qf2, qf2)):
                for tp, sp in zip(target.parameters(), source.parameters()):
                    tp.copy_(tp * (1.0 - tau) + sp * tau)

        expected[prefix + "qf1_loss"] = qf1_loss.item()
        expected[prefix + "qf2_loss"] = qf2_loss.item()
        expected[prefix + "policy_loss"] = policy_loss.item()
        expected[prefix + "alpha_loss"] = alpha_loss.item()
        expected[prefix + "log_pi"] = log_pi.mean().item()
        for name, module in (("actor", actor), ("qf1", qf1), ("qf2", qf2)):
            for i, p in enumerate(module.parameters()):
                expected[f"{prefix}grad/{name}/{i}"] = p.grad.numpy().copy()
        export_all(actor, qfs, log_alpha, prefix + "updated/", expected)

    clamped = float((actor.log_std(actor.trunk(obs)) > LOG_STD_MAX).float().mean())
    check = Checklist()
    worst = {}
    for name, mine, value in paired_arrays(expected, ours, "sac_torch_step", check):
        scale = np.maximum(1.0, np.abs(value))
        error = float(np.max(np.abs(mine - value) / scale))
        kind = name.split("/")[1] if "/" in name else name
        worst[kind] = max(worst.get(kind, 0.0), error)
        check(error <= TOLERANCE, f"{name:44s} max |corimp - torch| = {error:.2e}",
              show=not name.startswith("step1/updated/"))
    print("worst per kind:", {k: f"{v:.1e}" for k, v in worst.items()})
    print(f"log-std head outputs above the clamp: {clamped:.2f}")
    check(clamped > 0.0, "the fixture exercises the log-std clamp")
    print(f"{len(expected) - len(check.failed)}/{len(expected)} arrays match torch within {TOLERANCE}")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
