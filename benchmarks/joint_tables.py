"""Tables 2 and 3 with one parameter set (issue 27, item 5): the joint steady-state fit of
:mod:`frictiongym.eval.joint_tables` from the paper preset, its residuals per voltage (% of each
table's largest measured value), the leave-one-voltage-out prediction errors, and the same fit
with Table 1's mass and damping as a prior (relative sd 10 % and 20 %). Written to
``benchmarks/results/joint_tables.json``. The command line runs the same fit and writes the tables'
scenarios: ``frictiongym calibrate --joint --loo`` (``--prior`` for Table 1's). Usage::

    python benchmarks/joint_tables.py           # 1-4 minutes on 2 cores
    python benchmarks/joint_tables.py --no-loo  # the two fits only
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

from _results import start, write

from frictiongym.envs.core import paper_params
from frictiongym.eval.joint_tables import TABLE1, TABLE1_PRIOR_SD, format_joint, joint_fit
from frictiongym.eval.paper_data import paper_table

#: Table 1's mass and damping as a stated prior: relative standard deviations (those of
#: ``frictiongym calibrate --joint --prior``).
PRIOR_SD = TABLE1_PRIOR_SD


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-loo", action="store_true", help="skip the leave-one-voltage-out refits")
    ap.add_argument("--max-nfev", type=int, default=60, help="evaluation budget of each fit (default 60)")
    args = ap.parse_args(argv)
    run = start("joint_tables", None if argv is None else [sys.argv[0], *argv])
    tables = [paper_table(2), paper_table(3)]
    free = joint_fit(tables, paper_params(), max_nfev=args.max_nfev, leave_one_out=not args.no_loo)
    print(format_joint(free))
    prior = joint_fit(tables, paper_params(), prior_sd=PRIOR_SD, max_nfev=args.max_nfev)
    print(format_joint(prior))
    out = write(
        run,
        {
            "free": dataclasses.asdict(free),
            "with_table1_prior": {**dataclasses.asdict(prior), "prior_sd": PRIOR_SD},
            "table1": TABLE1,
        },
    )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
