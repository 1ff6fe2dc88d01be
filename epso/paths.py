"""Where the project's shipped data (robot model, scenarios, sweeps, claims, thesis reference) lives."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MODELS_DIR = ROOT / "models"
SCENARIOS_DIR = MODELS_DIR / "scenarios"
SWEEPS_DIR = MODELS_DIR / "sweeps"
CLAIMS_DIR = MODELS_DIR / "claims"
REFERENCE_DIR = ROOT / "reference"
THESIS_RESULTS = REFERENCE_DIR / "thesis-results.yaml"
