"""Reading what the mrfluid examples write: CSV files whose first lines are the scene plan's record
('#' lines, scene_plan::write_record), and the plan record itself (plan.txt). Shared by the plot
and study scripts in this folder; needs only the standard library."""
import csv
from pathlib import Path


def read_csv(path):
    """The rows (dicts) of a CSV file, skipping the plan's '#' lines at its head."""
    with open(path, newline="") as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def plan_record(out):
    """The plan's '# plan.key = value' record of a run (OUT/plan.txt), as floats where possible."""
    rec = {}
    p = Path(out) / "plan.txt"
    if p.exists():
        for line in p.read_text().splitlines():
            if line.startswith("# plan.") and " = " in line:
                k, v = line[len("# plan."):].split(" = ", 1)
                try:
                    rec[k] = float(v)
                except ValueError:
                    rec[k] = v
    return rec
