"""MkDocs hooks of the documentation site: page includes, and links to files of the repository.

The pages under ``docs/`` are written so that they read well on GitHub too. Two things need the build's help:

* **Includes.** ``<!-- include: FILE -->`` on a line of its own is replaced by the contents of ``FILE`` (relative
  to the page; an HTML comment, so GitHub shows nothing). A missing file is a warning, which fails
  ``mkdocs build --strict``. ``<!-- include-if-present: FILE -->`` is the same, but a missing file is left out
  without a warning: for a page a colleague is still writing.
* **Links to the repository.** A link that leaves ``docs/`` (``[spec](../comparisons/quick.yml)``) is right on
  GitHub but is no page of the site. The hook checks that its target exists in the checkout (a warning
  otherwise) and points it at ``repo_url``'s ``blob/<branch>/`` (``extra.repo_branch``, default ``main``) when
  ``mkdocs.yml`` sets a ``repo_url``; without one, at the file in the checkout, relative to the built page (right
  when the site is built inside the checkout, as ``docs/build.sh`` does, and opened from there).
* **Help texts.** ``<!-- cli-help: SUBCOMMAND -->`` is replaced by the output of ``sb3-olpomdp SUBCOMMAND --help``
  in a text block, run when the site is built: ``train`` and ``enjoy`` are rl-zoo3's commands, whose flags come
  from the installed rl-zoo3 (so the build needs the project installed with its ``harness`` extra).
"""

from __future__ import annotations

import logging
import os
import posixpath
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

log = logging.getLogger("mkdocs.hooks.sb3_olpomdp")

INCLUDE = re.compile(r"^<!--\s*include(-if-present)?:\s*(\S+)\s*-->[ \t]*$", re.M)
#: a Markdown link or image target: ``](target)`` or ``](target "title")``
LINK = re.compile(r"(\]\()([^)\s]+)((?:\s+\"[^\"]*\")?\))")
#: fenced code blocks, which hold no links
FENCE = re.compile(r"^(```|~~~).*?^\1[ \t]*$", re.M | re.S)
#: the scheme that carries a repository link from the Markdown (where MkDocs validates links) to the HTML
REPO_SCHEME = "repo-file:"
CLI_HELP = re.compile(r"^<!--\s*cli-help:\s*([a-z]+)\s*-->[ \t]*$", re.M)


def _repo_root(config: Any) -> Path:
    return Path(config["config_file_path"]).resolve().parent


def _include(markdown: str, page_dir: Path, depth: int = 0) -> str:
    def replace(match: re.Match[str]) -> str:
        optional, target = bool(match.group(1)), match.group(2)
        path = (page_dir / target).resolve()
        if not path.is_file():
            if not optional:
                log.warning("include: %s (from %s) does not exist", target, page_dir)
            return ""
        text = path.read_text(encoding="utf-8")
        return _include(text, path.parent, depth + 1) if depth < 3 else text

    return INCLUDE.sub(replace, markdown)


def _cli_help(markdown: str, root: Path) -> str:
    def replace(match: re.Match[str]) -> str:
        command = [sys.executable, "-m", "sb3_olpomdp.cli", match.group(1), "--help"]
        env = {**os.environ, "COLUMNS": "110", "SDL_VIDEODRIVER": "dummy"}
        proc = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True, timeout=300)
        if proc.returncode != 0:
            log.warning("cli-help: %s exited %d: %s", " ".join(command[2:]), proc.returncode, proc.stderr[-500:])
            return ""
        return f"```text\n$ sb3-olpomdp {match.group(1)} --help\n{proc.stdout.rstrip()}\n```"

    return CLI_HELP.sub(replace, markdown)


def _rewrite_repo_links(markdown: str, page_dir: Path, docs_dir: Path, root: Path, where: str) -> str:
    def replace(match: re.Match[str]) -> str:
        target = match.group(2)
        if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.I) or target.startswith(("#", "/")):
            return match.group(0)
        path_part, _, anchor = target.partition("#")
        resolved = Path(os.path.normpath(page_dir / path_part))
        if resolved == docs_dir or docs_dir in resolved.parents:
            return match.group(0)  # a page or file of the site: MkDocs checks it
        if root not in resolved.parents or not resolved.exists():
            log.warning("%s links to %r, which is not a file of the repository", where, target)
            return match.group(0)
        rel = resolved.relative_to(root).as_posix() + ("/" if resolved.is_dir() else "")
        return f"{match.group(1)}{REPO_SCHEME}{rel}{'#' + anchor if anchor else ''}{match.group(3)}"

    pieces, last = [], 0
    for fence in FENCE.finditer(markdown):
        pieces.append(LINK.sub(replace, markdown[last : fence.start()]))
        pieces.append(fence.group(0))
        last = fence.end()
    pieces.append(LINK.sub(replace, markdown[last:]))
    return "".join(pieces)


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    docs_dir = Path(config["docs_dir"]).resolve()
    page_dir = (docs_dir / page.file.src_uri).parent
    markdown = _cli_help(_include(markdown, page_dir), _repo_root(config))
    return _rewrite_repo_links(markdown, page_dir, docs_dir, _repo_root(config), page.file.src_uri)


def _repo_url(rel: str, attribute: str, page: Any, config: Any) -> str:
    path, _, anchor = rel.partition("#")
    anchor = f"#{anchor}" if anchor else ""
    if config.get("repo_url"):
        kind = "tree" if path.endswith("/") else ("raw" if attribute == "src" else "blob")
        branch = config["extra"].get("repo_branch", "main")
        return f"{config['repo_url'].rstrip('/')}/{kind}/{branch}/{path}{anchor}"
    start = Path(config["site_dir"]).resolve() / posixpath.dirname(page.file.dest_uri)
    relative = Path(os.path.relpath(_repo_root(config) / path, start)).as_posix()
    return relative + ("/" if path.endswith("/") else "") + anchor


def on_page_content(html: str, page: Any, config: Any, files: Any) -> str:
    def replace(match: re.Match[str]) -> str:
        attribute, rel = match.group(1), match.group(2)
        return f'{attribute}="{_repo_url(rel, attribute, page, config)}"'

    return re.sub(rf'(href|src)="{REPO_SCHEME}([^"]*)"', replace, html)
