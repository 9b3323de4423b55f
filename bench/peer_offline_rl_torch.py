#!/usr/bin/env python3
"""The PyTorch side of bench_offline_rl: TD3+BC updates as sfujim/TD3_BC's TD3_BC.train and IQL
updates as tinkoff-ai/CORL's ImplicitQLearning.train (Gaussian actor), with HalfCheetah shapes,
each update sampling its batch from a 100k-transition buffer the way the reference code does
(np.random.randint indices into tensors). Prints one JSON line: updates per wall-clock second and per
CPU-second of each (best of rounds)."""
import argparse
import copy
import json
import pathlib
import sys
import time

import numpy as np
import torch
import torch.nn.functional as F

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "test"))
from torch_models import two_hidden_mlp  # noqa: E402

STATE, ACTION, BATCH, HIDDEN, ROWS = 17, 6, 256, 256, 100000


def mlp(inputs, outputs, tanh=False):
    return two_hidden_mlp(inputs, outputs, HIDDEN, tanh)


class Buffer:
    def __init__(self):
        self.state = torch.rand(ROWS, STATE) * 2 - 1
        self.action = torch.rand(ROWS, ACTION) * 2 - 1
        self.next_state = torch.rand(ROWS, STATE) * 2 - 1
        self.reward = torch.rand(ROWS, 1) * 2 - 1
        self.not_done = torch.ones(ROWS, 1)

    def sample(self):
        ind = np.random.randint(0, ROWS, size=BATCH)
        return self.state[ind], self.action[ind], self.next_state[ind], self.reward[ind], self.not_done[ind]


class Td3Bc:
    def __init__(self):
        self.actor = mlp(STATE, ACTION, tanh=True)
        self.actor_target = copy.deepcopy(self.actor)
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=3e-4)
        self.q1, self.q2 = mlp(STATE + ACTION, 1), mlp(STATE + ACTION, 1)
        self.q1_target, self.q2_target = copy.deepcopy(self.q1), copy.deepcopy(self.q2)
        self.critic_optimizer = torch.optim.Adam(list(self.q1.parameters()) + list(self.q2.parameters()), lr=3e-4)
        self.total_it = 0

    def train(self, buffer):
        self.total_it += 1
        state, action, next_state, reward, not_done = buffer.sample()
        with torch.no_grad():
            noise = (torch.randn_like(action) * 0.2).clamp(-0.5, 0.5)
            next_action = (self.actor_target(next_state) + noise).clamp(-1.0, 1.0)
            next_sa = torch.cat([next_state, next_action], 1)
            target_q = reward + not_done * 0.99 * torch.min(self.q1_target(next_sa), self.q2_target(next_sa))
        sa = torch.cat([state, action], 1)
        critic_loss = F.mse_loss(self.q1(sa), target_q) + F.mse_loss(self.q2(sa), target_q)
        self.critic_optimizer.zero_grad()
        critic_loss.backward()
        self.critic_optimizer.step()
        if self.total_it % 2 == 0:
            pi = self.actor(state)
            q = self.q1(torch.cat([state, pi], 1))
            lmbda = 2.5 / q.abs().mean().detach()
            actor_loss = -lmbda * q.mean() + F.mse_loss(pi, action)
            self.actor_optimizer.zero_grad()
            actor_loss.backward()
            self.actor_optimizer.step()
            for net, target in ((self.q1, self.q1_target), (self.q2, self.q2_target), (self.actor, self.actor_target)):
                for param, target_param in zip(net.parameters(), target.parameters()):
                    target_param.data.copy_(0.005 * param.data + (1 - 0.005) * target_param.data)


class Iql:
    def __init__(self):
        self.actor = mlp(STATE, ACTION, tanh=True)
        self.log_std = torch.nn.Parameter(torch.zeros(ACTION))
        self.q1, self.q2 = mlp(STATE + ACTION, 1), mlp(STATE + ACTION, 1)
        self.q1_target, self.q2_target = copy.deepcopy(self.q1), copy.deepcopy(self.q2)
        self.vf = mlp(STATE, 1)
        self.actor_optimizer = torch.optim.Adam(list(self.actor.parameters()) + [self.log_std], lr=3e-4)
        self.q_optimizer = torch.optim.Adam(list(self.q1.parameters()) + list(self.q2.parameters()), lr=3e-4)
        self.v_optimizer = torch.optim.Adam(self.vf.parameters(), lr=3e-4)
        self.schedule = torch.optim.lr_scheduler.CosineAnnealingLR(self.actor_optimizer, 1000000)

    def train(self, buffer):
        obs, actions, next_obs, rewards, not_done = buffer.sample()
        rewards, not_done = rewards.squeeze(-1), not_done.squeeze(-1)
        sa = torch.cat([obs, actions], 1)
        with torch.no_grad():
            next_v = self.vf(next_obs).squeeze(-1)
            target_q = torch.min(self.q1_target(sa), self.q2_target(sa)).squeeze(-1)
        v = self.vf(obs).squeeze(-1)
        adv = target_q - v
        v_loss = torch.mean(torch.abs(0.7 - (adv < 0).float()) * adv ** 2)
        self.v_optimizer.zero_grad()
        v_loss.backward()
        self.v_optimizer.step()
        targets = rewards + not_done * 0.99 * next_v.detach()
        q_loss = sum(F.mse_loss(q(sa).squeeze(-1), targets) for q in (self.q1, self.q2)) / 2
        self.q_optimizer.zero_grad()
        q_loss.backward()
        self.q_optimizer.step()
        with torch.no_grad():
            for net, target in ((self.q1, self.q1_target), (self.q2, self.q2_target)):
                for param, target_param in zip(net.parameters(), target.parameters()):
                    target_param.data.copy_((1 - 0.005) * target_param.data + 0.005 * param.data)
        exp_adv = torch.exp(3.0 * adv.detach()).clamp(max=100.0)
        dist = torch.distributions.Normal(self.actor(obs), torch.exp(self.log_std.clamp(-20.0, 2.0)))
        actor_loss = torch.mean(exp_adv * -dist.log_prob(actions).sum(-1))
        self.actor_optimizer.zero_grad()
        actor_loss.backward()
        self.actor_optimizer.step()
        self.schedule.step()


def rate(agent, buffer, updates, rounds):
    """Best updates per wall-clock second and per CPU-second of the process over `rounds`."""
    for _ in range(20):
        agent.train(buffer)
    wall, cpu = 0.0, 0.0
    for _ in range(rounds):
        start, cpu_start = time.perf_counter(), time.process_time()
        for _ in range(updates):
            agent.train(buffer)
        wall = max(wall, updates / (time.perf_counter() - start))
        cpu = max(cpu, updates / (time.process_time() - cpu_start))
    return wall, cpu


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--updates", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--torch-threads", type=int, default=1)
    args = parser.parse_args()
    torch.set_num_threads(args.torch_threads)
    torch.manual_seed(0)
    np.random.seed(0)
    buffer = Buffer()
    result = {"torch": torch.__version__, "torch_threads": args.torch_threads}
    for name, agent in (("td3bc", Td3Bc()), ("iql", Iql())):
        result[name], result[name + "_per_cpu_second"] = rate(agent, buffer, args.updates, args.rounds)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
