"""One view in, everything the learner and the logs need out: φ (eq. 8), JDM (eq. 9–10), home?"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated

import numpy as np
from pydantic import Field

from homing.params import Strict
from homing.vision.histogram import HistogramBinner, PartHistograms
from homing.vision.jdm import TerminationRule, is_home, jdm_bar, jdm_to_views
from homing.vision.rbf import SigmaEstimator, rbf_features


class FeaturesConfig(Strict):
    """Section ``features`` of params.yaml: the histograms and the RBF layer (IV-C, IV-K)."""

    bin_size: Annotated[int, Field(ge=1, le=256)] = 3
    """b: bin width in grey levels (section V-A: b = 3, so |B| = 86 and n = 774)."""
    sigma_min: Annotated[float, Field(gt=0)]
    """Floor on each RBF width σ_i while eq. 19 is still undefined or 0 (not in the paper)."""
    parts: Annotated[int, Field(ge=1, le=16)] = 1
    """Vertical strips of the view whose histograms make the RBF features, each against the
    same strip of every stored view (ours; 1: the whole image, the paper's). The JDM and the
    termination read the whole image's histograms whatever this is."""

    def recorded(self) -> dict:
        """What a run records of this section: ``parts`` only where it is not the paper's 1,
        so a whole-image run's record and fingerprint are those of runs before it existed."""
        return self.model_dump(exclude=set() if self.parts > 1 else {"parts"})


@dataclass(frozen=True)
class ViewMeasures:
    """What one view yields."""

    phi: np.ndarray
    """φ(s_t), shape (n,), n = m·P·|C|·|B| (P = ``features.parts``, 1: the whole image);
    flat index ((j·P + p)·|C| + c)·|B| + i."""
    jdm: np.ndarray
    """JDM(c, j), shape (m, |C|), indexed [j, c]."""
    jdm_bar: np.ndarray
    """JDM-bar(j), shape (m,) (eq. 10)."""
    home: bool
    """The termination test with ψ."""
    hist: np.ndarray
    """The view's fraction histograms, shape (|C|, |B|)."""


class HomingVision:
    """Stored views of the goal plus the running σ statistics; turns a view into ``ViewMeasures``.

    Example::

        vision = HomingVision(stored_images, features, psi=0.01, termination="min_view_mean")
        m = vision.observe(image)          # m.phi → learner, m.jdm_bar → reward, m.home → done
    """

    def __init__(
        self,
        stored_views: Sequence[np.ndarray] | np.ndarray,
        features: FeaturesConfig,
        psi: float,
        termination: TerminationRule,
    ):
        stored_views = [np.asarray(v) for v in stored_views]
        if not stored_views:
            raise ValueError("need at least one stored view")
        self.features = features
        self.psi = psi
        """ψ: the termination threshold, calibrated on the fraction histograms' JDM scale."""
        self.termination = termination
        """Section IV-E's min over (c, j), or Fig. 3's min_j JDM-bar."""
        self.binner = HistogramBinner(features.bin_size, stored_views[0].shape)
        self.stored = np.stack([self.binner(v) for v in stored_views])  # (m, |C|, |B|)
        self.strips: PartHistograms | None = None
        self.stored_parts = self.stored  # what the features compare against
        if features.parts > 1:
            self.strips = PartHistograms(features.bin_size, stored_views[0].shape, features.parts)
            self.stored_parts = np.stack([self.strips(v)[0] for v in stored_views])  # (m, P, ...)
        self.sigma = SigmaEstimator(self.stored_parts.shape, features.sigma_min)

    @property
    def n_features(self) -> int:
        return self.stored_parts.size

    def observe(self, image: np.ndarray, update_sigma: bool = True) -> ViewMeasures:
        """Measure one view. With ``update_sigma`` (training) this view's differences join the
        eq. 19 sums *before* φ is computed, so σ covers every view seen so far, this one included;
        pass False for evaluation rollouts that must not change the features."""
        if self.strips is None:
            hist = self.binner(image)
            diff = hist[None] - self.stored  # h_i(s_t(c)) − h_i(v(c, j)), shape (m, |C|, |B|)
        else:
            parts, hist = self.strips(image)
            diff = parts[None] - self.stored_parts  # shape (m, P, |C|, |B|)
        if update_sigma:
            self.sigma.update(diff)
        phi = rbf_features(diff, self.sigma.sigma).reshape(-1)
        jdm_vc = jdm_to_views(hist, self.stored)
        home = is_home(jdm_vc, self.psi, self.termination)
        return ViewMeasures(phi=phi, jdm=jdm_vc, jdm_bar=jdm_bar(jdm_vc), home=home, hist=hist)

    def sigma_stats(self) -> dict[str, float]:
        return self.sigma.stats()

    def state_dict(self) -> dict[str, np.ndarray]:
        """σ statistics and the stored views' histograms, as arrays (``np.savez``-ready)."""
        return {
            **{f"sigma/{k}": v for k, v in self.sigma.state_dict().items()},
            "stored_hist": self.stored.copy(),
        }

    def load_state_dict(self, state: dict[str, np.ndarray]) -> None:
        if not np.array_equal(state["stored_hist"], self.stored):
            raise ValueError("state was saved with different stored views")
        self.sigma.load_state_dict(
            {k.removeprefix("sigma/"): v for k, v in state.items() if k.startswith("sigma/")}
        )
