"""The computed report (``ReportData``): what report.md shows, shared by the writer and the markdown."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from sim.report.claims import Claim
from sim.report.evaluate import ClaimTest
from sim.report.load import Store
from sim.report.observations import ReplicateOutcome, RobotObservation
from sim.report.studies import Study
from sim.report.thesis import OwnTest, SideRow


@dataclass(frozen=True)
class ReportData:
    """Everything report.md shows, computed from one store."""

    store: Store
    outcomes: tuple[ReplicateOutcome, ...]
    observations: tuple[RobotObservation, ...]
    claims_path: Path
    claims: tuple[Claim, ...]
    claim_tests: tuple[ClaimTest, ...]
    side: tuple[SideRow, ...]
    own: tuple[OwnTest, ...]
    studies: tuple[Study, ...]
    command: str
    figures: dict[str, Path] = field(default_factory=dict)
    """Figure key -> path relative to the report's folder."""
