"""``postproc freecad install [--dir DIR]``: put the post processor where FreeCAD finds it.

FreeCAD 0.20 looks for ``NAME_post.py`` in the Path preference ``DefaultFilePath``, then in
its macro folder (``$FREECAD_USER_HOME`` when set, else ``~/.local/share/FreeCAD/Macro``),
then in its own ``PathScripts/post``. The install writes ``postproc_post.py`` (atomically)
into the macro folder or ``--dir``, with the site-packages folder of the running postproc
(and its dependencies) written into it, and prints how to start FreeCAD so that FreeCAD imports postproc and its
numpy (``PYTHONPATH=<site-packages>``).
"""

from __future__ import annotations

import os
import sys
import sysconfig
from pathlib import Path
from typing import Optional

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="FreeCAD CAM: install postproc as a FreeCAD post processor.")

POST_FILE = "postproc_post.py"


@app.callback()
def _group() -> None:
    """FreeCAD CAM: install postproc as a FreeCAD post processor."""


def macro_dir() -> Path:
    """FreeCAD 0.20's user macro folder: $FREECAD_USER_HOME, else ~/.local/share/FreeCAD/Macro."""
    home = os.environ.get("FREECAD_USER_HOME")
    if home:
        return Path(home)
    return Path.home() / ".local" / "share" / "FreeCAD" / "Macro"


def python_path() -> str:
    """What FreeCAD's PYTHONPATH must hold: the running environment's site-packages (numpy,
    scipy, numba, ... and postproc), and postproc's own folder when it is elsewhere (an
    editable install), joined by ``os.pathsep``."""
    import postproc

    folders = []
    for folder in (sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"],
                   str(Path(postproc.__file__).resolve().parent.parent)):
        folder = str(Path(folder).resolve())
        if folder not in folders:
            folders.append(folder)
    return os.pathsep.join(folders)


def post_module_text(site: str) -> str:
    """The post module with ``POSTPROC_SITE_PACKAGES`` set to ``site`` (a PYTHONPATH)."""
    template = (Path(__file__).parent / POST_FILE).read_text(encoding="utf-8")
    marker = "POSTPROC_SITE_PACKAGES = None\n"
    if marker not in template:
        raise RuntimeError(f"{POST_FILE}: the line {marker.strip()!r} is missing")
    return template.replace(marker, f"POSTPROC_SITE_PACKAGES = {str(site)!r}\n", 1)


@app.command()
def install(
    directory: Optional[Path] = typer.Option(
        None, "--dir", "-d", help="Folder to write postproc_post.py into (default: FreeCAD's macro folder)."
    ),
) -> None:
    """Write postproc_post.py where FreeCAD looks for post processors and print how to start FreeCAD."""
    from ..errors import PostprocError
    from ..writers import atomic_open

    folder = directory if directory is not None else macro_dir()
    site = python_path()
    target = folder / POST_FILE
    try:
        with atomic_open(target) as handle:
            handle.write(post_module_text(site))
    except (OSError, PostprocError) as error:
        typer.echo(f"postproc freecad install: cannot write {target}: {getattr(error, 'strerror', None) or error}", err=True)
        raise typer.Exit(1)
    typer.echo(f"wrote {target}")
    typer.echo("Start FreeCAD so that it imports postproc and its numpy:")
    typer.echo(f"  PYTHONPATH={site} freecad")
    if sys.base_prefix != "/usr":
        typer.echo(f"(this postproc runs on {sys.executable}; Debian's FreeCAD runs /usr/bin/python3: "
                   "for FreeCAD, install postproc in a venv made with /usr/bin/python3 -m venv)")
    typer.echo("then in the Job's Output tab choose the processor 'postproc' with arguments such as:")
    typer.echo("  --machine redundant --feed auto --tolerance 0.0001 --report json,html")
    if directory is not None:
        typer.echo(f"(FreeCAD finds posts in its macro folder {macro_dir()} or in the Path preference "
                   f"'DefaultFilePath'; {folder} must be one of them)")
