#!/usr/bin/env python3
"""Every relative link in README.md and docs/**/*.md names a file or folder of the repository.

Usage: links.py REPOSITORY_ROOT. Prints each broken link as FILE:LINE: TARGET and exits 1 if any.
"""
import pathlib
import re
import sys

LINK = re.compile(r"\]\(([^)\s]+)\)")


def broken_links(root):
    pages = [root / "README.md"] + sorted((root / "docs").rglob("*.md"))
    for page in pages:
        for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
            for target in LINK.findall(line):
                if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                    continue  # a URL or an anchor on the same page
                path = target.split("#", 1)[0]
                if not (page.parent / path).exists():
                    yield f"{page.relative_to(root)}:{number}: {target}"


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    broken = list(broken_links(root))
    for line in broken:
        print(line)
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
