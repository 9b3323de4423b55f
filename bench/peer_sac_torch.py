#!/usr/bin/env python3
"""The PyTorch peer of bench_sac_update: rlkit's SAC update (the same networks, test/torch_models.py,
and the same losses and step order as test/check_sac_torch.py) on halfcheetah-shaped random batches,
256x256 networks, batch 256. Prints one JSON line: {"updates_per_second": ..., "torch_threads": ..., "seconds": ...}."""
import argparse
import json
import pathlib
import sys
import time

import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "test"))
from torch_models import TanhGaussianActor, mlp  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--updates", type=int, default=300)
    parser.add_argument("--torch-threads", type=int, default=1)
    parser.add_argument("--state-dim", type=int, default=17)
    parser.add_argument("--action-dim", type=int, default=6)
    parser.add_argument("--hidden", type=int, default=256)
    parser.add_argument("--batch", type=int, default=256)
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    torch.manual_seed(0)
    s, a, h, b = args.state_dim, args.action_dim, args.hidden, args.batch
    actor = TanhGaussianActor(s, a, h)
    qf1, qf2 = mlp([s + a, h, h, 1], False), mlp([s + a, h, h, 1], False)
    target_qf1, target_qf2 = mlp([s + a, h, h, 1], False), mlp([s + a, h, h, 1], False)
    target_qf1.load_state_dict(qf1.state_dict())
    target_qf2.load_state_dict(qf2.state_dict())
    log_alpha = torch.zeros(1, requires_grad=True)
    optimizers = [torch.optim.Adam([log_alpha], lr=3e-4), torch.optim.Adam(actor.parameters(), lr=3e-4),
                  torch.optim.Adam(qf1.parameters(), lr=3e-4), torch.optim.Adam(qf2.parameters(), lr=3e-4)]
    batches = [(torch.randn(b, s), torch.rand(b, a) * 2 - 1, torch.randn(b, 1), torch.randn(b, s),
                (torch.rand(b, 1) < 0.01).float()) for _ in range(8)]

    def update(batch):
        obs, actions, rewards, next_obs, terminals = batch
        new_actions, log_pi = actor.rsample_and_logprob(obs)
        alpha_loss = -(log_alpha * (log_pi - a).detach()).mean()
        alpha = log_alpha.exp()
        sa = torch.cat([obs, new_actions], 1)
        policy_loss = (alpha * log_pi - torch.min(qf1(sa), qf2(sa))).mean()
        sa_data = torch.cat([obs, actions], 1)
        q1_pred, q2_pred = qf1(sa_data), qf2(sa_data)
        next_actions, next_log_pi = actor.rsample_and_logprob(next_obs)
        nsa = torch.cat([next_obs, next_actions], 1)
        target = torch.min(target_qf1(nsa), target_qf2(nsa)) - alpha * next_log_pi
        q_target = rewards + (1.0 - terminals) * 0.99 * target
        qf1_loss = torch.nn.functional.mse_loss(q1_pred, q_target.detach())
        qf2_loss = torch.nn.functional.mse_loss(q2_pred, q_target.detach())
        for optimizer, loss in zip(optimizers, (alpha_loss, policy_loss, qf1_loss, qf2_loss)):
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
        with torch.no_grad():
            for target_net, net in ((target_qf1, qf1), (target_qf2, qf2)):
                for tp, p in zip(target_net.parameters(), net.parameters()):
                    tp.mul_(1 - 5e-3).add_(p, alpha=5e-3)

    for i in range(20):
        update(batches[i % len(batches)])
    start = time.perf_counter()
    for i in range(args.updates):
        update(batches[i % len(batches)])
    seconds = time.perf_counter() - start
    print(json.dumps({"updates_per_second": args.updates / seconds, "torch_threads": args.torch_threads,
                      "seconds": seconds}))


if __name__ == "__main__":
    main()
