"""The T-Dex nearest-neighbour policy and its baselines, by configuration of one class.

    "we find the nearest neighbours of the current observation in the demonstration data [...]
     and execute the action of the nearest neighbour" (Guzey et al., 2023, §III-C)

`NearestNeighbourPolicy` ranks the index's frames by the weighted sum of per-modality scaled L2
distances (`knn.MultiModalSearch`), looks at the ``k`` best, and takes the first that is not
in its reject buffer (a FIFO of the last ``reject`` frames it chose, so a policy stuck on one
frame moves on); if all k are in the buffer it takes the nearest. The action is the chosen
frame's next step inside its own episode, and only frames that have one are candidates.

`POLICIES` names the paper's policies:

| policy | modalities (weight) | tactile encoder |
|---|---|---|
| T-Dex | tactile 1, image 1 | BYOL on play data |
| NN-Image | image 1 | - |
| NN-Tactile | tactile 1 | BYOL on play data |
| NN-Task | tactile 1, image 1 | BYOL on the task demonstrations only |
| NN-Torque | torque 1, image 1 | - (the hand's joint torques stand in for touch) |

The paper weighs tactile 2 : image 1 on bottle-cap opening and equally elsewhere; weights, k,
the buffer size and the scaling are options.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from tdex_models.index import FrameIndex
from tdex_models.knn import MultiModalSearch, Neighbours

DEFAULT_K = 20  # the original used 15-20 neighbours
DEFAULT_REJECT = 10  # the paper's buffer size (joystick: 3)

POLICIES: dict[str, dict[str, float]] = {
    "T-Dex": {"tactile": 1.0, "image": 1.0},
    "NN-Image": {"image": 1.0},
    "NN-Tactile": {"tactile": 1.0},
    "NN-Task": {"tactile": 1.0, "image": 1.0},  # same weights; the index's tactile encoder differs
    "NN-Torque": {"torque": 1.0, "image": 1.0},
}


@dataclass
class Decision:
    """What the policy chose for one observation."""

    row: int  # index row of the chosen neighbour
    action: np.ndarray  # (23,) its next step's action
    neighbours: Neighbours  # the k candidates (batch of one), best first


class NearestNeighbourPolicy:
    """Weighted multi-modal nearest neighbour with a reject buffer; see the module docstring."""

    def __init__(
        self,
        index: FrameIndex,
        weights: dict[str, float],
        k: int = DEFAULT_K,
        reject: int = DEFAULT_REJECT,
        scaling: str = "minmax",
        exclude: np.ndarray | None = None,
    ):
        """``exclude`` (N,) bool marks index rows the policy may never return (e.g. a held-out demo)."""
        if k < 1 or reject < 0:
            raise ValueError(f"k must be >= 1 and reject >= 0, got k={k}, reject={reject}")
        candidates = index.has_next if exclude is None else index.has_next & ~exclude
        if not candidates.any():
            raise ValueError("no index frame has a next step to act from")
        self.index = index
        self.k = k
        self.search = MultiModalSearch.build(index.features, weights, scaling, candidates)
        self.buffer: deque[int] = deque(maxlen=reject)

    def reset(self) -> None:
        """Forget the reject buffer (call at the start of every rollout)."""
        self.buffer.clear()

    def choose(self, neighbours: Neighbours, i: int = 0) -> int:
        """Pick from row ``i`` of a batch of neighbours, updating the reject buffer."""
        rows = neighbours.rows[i]
        chosen = next((int(r) for r in rows if int(r) not in self.buffer), int(rows[0]))
        if self.buffer.maxlen:
            self.buffer.append(chosen)
        return chosen

    def act(self, observation: dict[str, np.ndarray]) -> Decision:
        """One observation (``{modality: (D,)}``, already embedded) -> the action to execute."""
        neighbours = self.search.search({m: np.atleast_2d(v) for m, v in observation.items()}, self.k)
        row = self.choose(neighbours)
        return Decision(row=row, action=self.index.next_action[row], neighbours=neighbours)

    def rollout(self, observations: dict[str, np.ndarray]) -> np.ndarray:
        """Act on a sequence of T observations (``{modality: (T, D)}``) from a fresh buffer: (T,) rows.

        The search runs as one batch; only the buffer is sequential, so this equals T calls of `act`.
        """
        self.reset()
        neighbours = self.search.search(observations, self.k)
        return np.array([self.choose(neighbours, i) for i in range(len(neighbours.rows))], dtype=np.int64)
