"""The README an animator reads, and the research record beside it."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
RECORD = ROOT / "docs" / "results.md"


def test_the_readme_is_short_and_says_where_the_record_is() -> None:
    assert len(README.splitlines()) <= 350
    headings = re.findall(r"^## (.+)$", README, flags=re.M)
    for wanted in ("Quick start", "Two commands", "Install into Blender (4.2 LTS and newer)", "The panel",
                   "Parameters", "Python API", "Batch", "Results", "Supported versions and platforms"):  # fmt: skip
        assert wanted in headings
    assert "docs/results.md" in README and RECORD.is_file()


def test_every_file_the_readme_and_the_record_name_is_in_the_checkout() -> None:
    for text, base in ((README, ROOT), (RECORD.read_text(), RECORD.parent)):
        for link in re.findall(r"\]\(([^)#]+)\)", text):
            assert (base / link).exists(), link
        for script in re.findall(r"bench/[a-z_]+\.py", text):
            assert (ROOT / script).is_file(), script
