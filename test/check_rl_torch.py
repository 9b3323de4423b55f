#!/usr/bin/env python3
"""TD3+BC and IQL updates against PyTorch: from identical weights and batches, 12 updates of corimp must
give the reference implementations' gradients (every parameter of every network, each update) within
1e-4 of the network's largest |g| in that update, their networks within 1e-4 (absolute) and their
losses within 1e-4 relative. Gradients are compared because Adam's first steps are about lr·sign(g):
a gradient off by a factor would still give the right parameters.

- TD3+BC as sfujim/TD3_BC's TD3_BC.train, twice: the paper's α 2.5 with policy_freq 2, and α 0.5 with
  policy_freq 3, where the behaviour-cloning term carries a good part of the actor gradient (the script
  checks that it does). Critic-only updates and the delayed actor and target steps alternate; both sides
  use the same target-policy noise.
- IQL as tinkoff-ai/CORL's ImplicitQLearning.train, Gaussian and deterministic actor, with a cosine
  schedule one step longer than the run, so every update runs at a different actor learning rate.
The C++ side is bin/rl_torch_step; arrays travel as torch_exchange.py writes them."""
import copy
import sys

import numpy as np
import torch
import torch.nn.functional as F

from check_lib import Checklist
from torch_exchange import paired_arrays, run_cpp_side, setup
from torch_models import two_hidden_mlp

TOLERANCE = 1e-4
STATE, ACTION, BATCH, HIDDEN = 17, 6, 256, 256
UPDATES = 12


def mlp(inputs, outputs, tanh=False):
    return two_hidden_mlp(inputs, outputs, HIDDEN, tanh)


def linears(net):
    return [m for m in net if isinstance(m, torch.nn.Linear)]


def export(net, prefix, arrays):
    for k, layer in enumerate(linears(net)):
        arrays[f"{prefix}layer{k}/weight"] = layer.weight.detach().numpy().copy()
        arrays[f"{prefix}layer{k}/bias"] = layer.bias.detach().numpy().copy()[None, :]


def make_batches():
    batches = []
    for _ in range(UPDATES):
        batches.append({"states": torch.randn(BATCH, STATE), "actions": torch.rand(BATCH, ACTION) * 2 - 1,
                        "rewards": torch.randn(BATCH, 1), "next_states": torch.randn(BATCH, STATE),
                        "dones": (torch.rand(BATCH, 1) < 0.1).float()})
    return batches


def export_batches(batches, tag, arrays):
    for i, batch in enumerate(batches):
        for key, value in batch.items():
            arrays[f"{tag}/batch{i}/{key}"] = value.numpy()


def export_gradients(parameters, prefix, expected):
    for i, p in enumerate(parameters):
        expected[f"{prefix}{i}"] = p.grad.detach().numpy().copy()


def flat_gradient(loss, parameters):
    return torch.cat([g.flatten() for g in torch.autograd.grad(loss, parameters, retain_graph=True)])


def td3bc_reference(arrays, expected, tag, alpha, policy_freq):
    """sfujim/TD3_BC TD3_BC.train, the critics as two Sequentials under one Adam. Returns the smallest
    share (over the actor steps) that the behaviour-cloning term has in the actor gradient's norm."""
    actor, critic1, critic2 = mlp(STATE, ACTION, tanh=True), mlp(STATE + ACTION, 1), mlp(STATE + ACTION, 1)
    actor_target, critic1_target, critic2_target = (copy.deepcopy(n) for n in (actor, critic1, critic2))
    for net, name in ((actor, "actor/"), (actor_target, "actor_target/"), (critic1, "critic1/"),
                      (critic2, "critic2/"), (critic1_target, "critic1_target/"), (critic2_target, "critic2_target/")):
        export(net, f"{tag}/init/" + name, arrays)
    arrays[f"{tag}/alpha"], arrays[f"{tag}/policy_freq"] = alpha, policy_freq
    actor_optimizer = torch.optim.Adam(actor.parameters(), lr=3e-4)
    critic_optimizer = torch.optim.Adam(list(critic1.parameters()) + list(critic2.parameters()), lr=3e-4)
    discount, tau, policy_noise, noise_clip = 0.99, 0.005, 0.2, 0.5
    batches = make_batches()
    export_batches(batches, tag, arrays)
    bc_share = 1.0
    for it, batch in enumerate(batches, start=1):
        state, action, reward = batch["states"], batch["actions"], batch["rewards"]
        next_state, not_done = batch["next_states"], 1.0 - batch["dones"]
        standard_noise = torch.randn(BATCH, ACTION)
        arrays[f"{tag}/batch{it - 1}/noise"] = standard_noise.numpy()
        with torch.no_grad():
            noise = (standard_noise * policy_noise).clamp(-noise_clip, noise_clip)
            next_action = (actor_target(next_state) + noise).clamp(-1.0, 1.0)
            next_sa = torch.cat([next_state, next_action], 1)
            target_q = reward + not_done * discount * torch.min(critic1_target(next_sa), critic2_target(next_sa))
        sa = torch.cat([state, action], 1)
        critic_loss = F.mse_loss(critic1(sa), target_q) + F.mse_loss(critic2(sa), target_q)
        critic_optimizer.zero_grad()
        critic_loss.backward()
        critic_optimizer.step()
        prefix = f"{tag}/step{it}/"
        expected[prefix + "critic_loss"] = critic_loss.item()
        export_gradients(critic1.parameters(), prefix + "grad/critic1/", expected)
        export_gradients(critic2.parameters(), prefix + "grad/critic2/", expected)
        if it % policy_freq == 0:
            pi = actor(state)
            q = critic1(torch.cat([state, pi], 1))
            lmbda = alpha / q.abs().mean().detach()
            bc_loss = F.mse_loss(pi, action)
            actor_loss = -lmbda * q.mean() + bc_loss
            total = flat_gradient(actor_loss, list(actor.parameters())).norm()
            bc_share = min(bc_share, float(flat_gradient(bc_loss, list(actor.parameters())).norm() / total))
            actor_optimizer.zero_grad()
            actor_loss.backward()
            export_gradients(actor.parameters(), prefix + "grad/actor/", expected)
            actor_optimizer.step()
            with torch.no_grad():
                for net, target in ((critic1, critic1_target), (critic2, critic2_target), (actor, actor_target)):
                    for param, target_param in zip(net.parameters(), target.parameters()):
                        target_param.data.copy_(tau * param.data + (1 - tau) * target_param.data)
            expected[prefix + "actor_loss"] = actor_loss.item()
            expected[prefix + "lambda"] = lmbda.item()
        for net, name in ((actor, "actor/"), (actor_target, "actor_target/"), (critic1, "critic1/"),
                          (critic2, "critic2/"), (critic1_target, "critic1_target/"),
                          (critic2_target, "critic2_target/")):
            export(net, prefix + name, expected)
    return bc_share


def iql_reference(arrays, expected, deterministic):
    """tinkoff-ai/CORL iql.py ImplicitQLearning.train (GaussianPolicy or DeterministicPolicy)."""
    tag = "iql_det" if deterministic else "iql"
    beta, expectile, discount, tau, max_steps = 3.0, 0.7, 0.99, 0.005, UPDATES + 1
    actor, q1, q2, value = mlp(STATE, ACTION, tanh=True), mlp(STATE + ACTION, 1), mlp(STATE + ACTION, 1), mlp(STATE, 1)
    # a log σ away from 0 so that its gradient is exercised with σ != 1
    log_std = torch.nn.Parameter(torch.full((ACTION,), -0.5))
    # Q spread around 1.5 above V, so that some advantage weights exp(3 A) pass the clip at 100
    with torch.no_grad():
        for q in (q1, q2):
            linears(q)[-1].weight.mul_(30.0)
            linears(q)[-1].bias.add_(1.5)
    q1_target, q2_target = copy.deepcopy(q1), copy.deepcopy(q2)
    for net, name in ((actor, "actor/"), (q1, "q1/"), (q2, "q2/"), (q1_target, "q1_target/"),
                      (q2_target, "q2_target/"), (value, "value/")):
        export(net, f"{tag}/init/" + name, arrays)
    if not deterministic:
        arrays[f"{tag}/init/actor/log_std"] = log_std.detach().numpy()[None, :].copy()
    actor_parameters = list(actor.parameters()) + ([] if deterministic else [log_std])
    actor_optimizer = torch.optim.Adam(actor_parameters, lr=3e-4)
    q_optimizer = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), lr=3e-4)
    v_optimizer = torch.optim.Adam(value.parameters(), lr=3e-4)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(actor_optimizer, max_steps)
    batches = make_batches()
    export_batches(batches, tag, arrays)
    for it, batch in enumerate(batches, start=1):
        obs, actions = batch["states"], batch["actions"]
        rewards, dones = batch["rewards"].squeeze(-1), batch["dones"].squeeze(-1)
        sa = torch.cat([obs, actions], 1)
        with torch.no_grad():
            next_v = value(batch["next_states"]).squeeze(-1)
        # _update_v
        with torch.no_grad():
            target_q = torch.min(q1_target(sa), q2_target(sa)).squeeze(-1)
        v = value(obs).squeeze(-1)
        adv = target_q - v
        v_loss = torch.mean(torch.abs(expectile - (adv < 0).float()) * adv ** 2)
        v_optimizer.zero_grad()
        v_loss.backward()
        v_optimizer.step()
        prefix = f"{tag}/step{it}/"
        export_gradients(value.parameters(), prefix + "grad/value/", expected)
        # _update_q
        targets = rewards + (1.0 - dones) * discount * next_v.detach()
        q_loss = sum(F.mse_loss(q(sa).squeeze(-1), targets) for q in (q1, q2)) / 2
        q_optimizer.zero_grad()
        q_loss.backward()
        q_optimizer.step()
        export_gradients(q1.parameters(), prefix + "grad/q1/", expected)
        export_gradients(q2.parameters(), prefix + "grad/q2/", expected)
        with torch.no_grad():
            for net, target in ((q1, q1_target), (q2, q2_target)):
                for param, target_param in zip(net.parameters(), target.parameters()):
                    target_param.data.copy_((1 - tau) * target_param.data + tau * param.data)
        # _update_policy
        exp_adv = torch.exp(beta * adv.detach()).clamp(max=100.0)
        mean = actor(obs)
        if deterministic:
            bc_losses = torch.sum((mean - actions) ** 2, dim=1)
        else:
            dist = torch.distributions.Normal(mean, torch.exp(log_std.clamp(-20.0, 2.0)))
            bc_losses = -dist.log_prob(actions).sum(-1)
        actor_loss = torch.mean(exp_adv * bc_losses)
        expected[prefix + "actor_lr"] = actor_optimizer.param_groups[0]["lr"]
        actor_optimizer.zero_grad()
        actor_loss.backward()
        export_gradients(actor_parameters, prefix + "grad/actor/", expected)
        actor_optimizer.step()
        schedule.step()
        expected[prefix + "value_loss"] = v_loss.item()
        expected[prefix + "q_loss"] = q_loss.item()
        expected[prefix + "actor_loss"] = actor_loss.item()
        for net, name in ((actor, "actor/"), (q1, "q1/"), (q2, "q2/"), (q1_target, "q1_target/"),
                          (q2_target, "q2_target/"), (value, "value/")):
            export(net, prefix + name, expected)
        if not deterministic:
            expected[prefix + "actor/log_std"] = log_std.detach().numpy()[None, :].copy()
    expected[f"{tag}/clipped_weights"] = float((torch.exp(beta * adv) > 100.0).float().mean())
    expected[f"{tag}/min_weight"] = float(exp_adv.min())


def gradient_scales(expected):
    """The largest |g| over all parameters of each network's gradient in each update: what a gradient
    difference is measured against (a lone output bias is a mean of residuals that nearly cancel, so
    its own size would turn float rounding into a large relative error)."""
    scales = {}
    for name, value in expected.items():
        if "/grad/" in name:
            network = name.rsplit("/", 1)[0]
            scales[network] = max(scales.get(network, 0.0), float(np.max(np.abs(value))))
    return scales


def difference(name, mine, value, scales):
    """max |corimp - torch|, scaled: gradients by their network's largest |g| in that update, a loss
    (up to ~1e3 with the spread Q below) by its size, parameters not at all."""
    error = float(np.max(np.abs(mine - value)))
    if "/grad/" in name:
        return error / max(scales[name.rsplit("/", 1)[0]], 1e-12)
    return error / (max(1.0, abs(float(value.flat[0]))) if value.size == 1 else 1.0)


def main():
    bin_dir, work = setup()

    arrays, expected = {}, {}
    bc_share = {tag: td3bc_reference(arrays, expected, tag, alpha, policy_freq)
                for tag, alpha, policy_freq in (("td3bc", 2.5, 2), ("td3bc_bc", 0.5, 3))}
    iql_reference(arrays, expected, deterministic=False)
    iql_reference(arrays, expected, deterministic=True)
    arrays["iql/max_steps"] = UPDATES + 1
    arrays["updates"] = UPDATES
    ours = run_cpp_side(bin_dir, "rl_torch_step", work, arrays)

    check, worst, scales = Checklist(), {}, gradient_scales(expected)
    # the fixture's statistics are not arrays of the C++ side
    compared = {name: value for name, value in expected.items() if not name.endswith(("clipped_weights", "min_weight"))}
    checked = len(compared)
    for name, mine, value in paired_arrays(compared, ours, "rl_torch_step", check):
        error = difference(name, mine, value, scales)
        kind = "gradient" if "/grad/" in name else "loss" if value.size == 1 else "parameter"
        worst[kind] = max(worst.get(kind, 0.0), error)
        check(error <= TOLERANCE, f"{name:44s} |corimp - torch| = {error:.2e}" +
              (f" (torch {float(value.flat[0]):.6g})" if value.size == 1 else ""),
              show=kind == "loss" and name.split("/")[1] in ("step1", f"step{UPDATES}"))
    print("largest difference per kind (gradients relative to their network's max |g|):",
          {k: f"{v:.1e}" for k, v in worst.items()})
    gradients = sum("/grad/" in n for n in expected)
    print(f"gradients compared: {gradients} tensors over {UPDATES} updates")
    for tag, share in bc_share.items():
        print(f"{tag}: the behaviour-cloning term is at least {share:.2f} of the actor gradient's norm")
    check(0.2 < bc_share["td3bc_bc"] < 0.8, "td3bc_bc mixes the BC and Q terms in its actor gradient")
    clipped, smallest = expected["iql/clipped_weights"], expected["iql/min_weight"]
    print(f"IQL advantage weights in the last update: {clipped:.2f} clipped at 100, smallest {smallest:.2f}")
    check(0.05 < clipped < 0.95, "the fixture exercises both sides of the advantage-weight clip")
    print(f"{checked - len(check.failed)}/{checked} arrays match torch within {TOLERANCE}")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
