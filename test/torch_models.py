"""The PyTorch networks the cross-checks compare corimp against and the peer benches time: rlkit's SAC
(test/check_sac_torch.py, bench/peer_sac_torch.py) and the TD3+BC / IQL networks
(test/check_rl_torch.py, bench/peer_offline_rl_torch.py)."""
import math

import torch

LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0  # rlkit's clamp of the actor's log std


def mlp(sizes, final_relu):
    """Linear layers of widths `sizes` with ReLU between them (and after the last if `final_relu`)."""
    layers = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2 or final_relu:
            layers.append(torch.nn.ReLU())
    return torch.nn.Sequential(*layers)


def two_hidden_mlp(inputs, outputs, hidden, tanh=False):
    """inputs -> hidden -> hidden -> outputs with ReLUs, and a final Tanh for a deterministic actor."""
    return torch.nn.Sequential(*mlp([inputs, hidden, hidden, outputs], final_relu=False),
                               *([torch.nn.Tanh()] if tanh else []))


class TanhGaussianActor(torch.nn.Module):
    """rlkit TanhGaussianPolicy: hidden fcs, last_fc (mean), last_fc_log_std."""

    def __init__(self, state_dim, action_dim, hidden):
        super().__init__()
        self.trunk = mlp([state_dim, hidden, hidden], final_relu=True)
        self.mean = torch.nn.Linear(hidden, action_dim)
        self.log_std = torch.nn.Linear(hidden, action_dim)

    def rsample_and_logprob(self, obs, eps=None):
        """tanh(z), z = mean + std * eps, and its log-probability; eps ~ N(0, 1) is drawn unless given."""
        h = self.trunk(obs)
        mean = self.mean(h)
        std = torch.exp(torch.clamp(self.log_std(h), LOG_STD_MIN, LOG_STD_MAX))
        z = mean + std * (torch.randn_like(mean) if eps is None else eps)  # rlkit TanhNormal.rsample_with_pretanh
        log_prob = torch.distributions.Normal(mean, std).log_prob(z)
        correction = -2.0 * (math.log(2.0) - z - torch.nn.functional.softplus(-2.0 * z))
        return torch.tanh(z), (log_prob + correction).sum(dim=1, keepdim=True)
