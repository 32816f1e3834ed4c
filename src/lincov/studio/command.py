"""``lincov studio [MISSION] [--port N] [--no-browser]`` (loaded lazily by the CLI group)."""
from __future__ import annotations

import socket
import sys

import click


@click.command("studio")
@click.argument("mission", required=False, type=click.Path(dir_okay=False))
@click.option("--port", default=8765, show_default=True, help="port on 127.0.0.1 (0: any free port)")
@click.option("--no-browser", is_flag=True, help="do not open a browser")
def studio_command(mission: str | None, port: int, no_browser: bool) -> None:
    """The studio: edit, check and run a mission in the browser (127.0.0.1 only)."""
    import uvicorn

    from lincov.studio.app import create_app

    ctx = click.get_current_context()
    obj = ctx.find_root().obj or {}
    mission = mission or "mission.yaml"
    app = create_app(mission, allow_roots=tuple(obj.get("allow_roots", ())))
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(("127.0.0.1", port))
    except OSError as exc:
        raise click.ClickException(f"cannot listen on 127.0.0.1:{port}: {exc.strerror}; try --port 0")
    url = f"http://127.0.0.1:{sock.getsockname()[1]}/"
    what = mission if app.workspace.exists() else f"{mission} (new: choose a template in the page)"
    click.echo(f"lincov studio: {what} at {url} (Ctrl-C stops it)", err=True)
    if not no_browser:
        import webbrowser

        webbrowser.open(url)
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="off"))
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:  # pragma: no cover - interactive
        sys.exit(130)
