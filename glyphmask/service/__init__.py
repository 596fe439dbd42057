"""glyphmask HTTP service: a thin FastAPI shell over the library (``uvicorn glyphmask.service.app:app``)."""

__all__ = ["Settings", "create_app", "run", "serve_command"]


def __getattr__(name):
    # Lazy: importing the package (e.g. for Settings or the CLI hook) does not build the module-level app.
    if name == "create_app":
        from .app import create_app

        return create_app
    if name == "Settings":
        from .settings import Settings

        return Settings
    if name in ("serve_command", "run"):
        from . import serve

        return getattr(serve, name)
    raise AttributeError(name)
