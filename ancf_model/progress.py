"""Progress bars for long library calls (tqdm, the optional extra ``progress``).

Off by default: library functions take ``progress=False`` and only then import
tqdm (``pip install "ancf-fmu[progress]"``), so the package imports without it
and an FMU (which bundles this package) never needs it.  A bar only reports:
it never changes a result.
"""

EXTRA = "progress"


class _Silent:
    """The bar of ``progress=False``: does nothing."""

    def update(self, n=1) -> None:
        """Ignore ``n`` units of work."""

    def set_postfix_str(self, text: str) -> None:
        """Ignore a status text."""

    def close(self) -> None:
        """Nothing to close."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def bar(enabled: bool, total: float, desc: str, unit: str):
    """A tqdm progress bar, or a silent stand-in when ``enabled`` is False.

    Parameters
    ----------
    enabled : bool
        Show a bar (needs tqdm).
    total : float
        Units of work to the end (e.g. steps).
    desc : str
        Label in front of the bar.
    unit : str
        Name of one unit (``"step"``, ``"load step"``).

    Returns
    -------
    object
        With ``update(n)``, ``set_postfix_str(text)``, ``close()``; a context
        manager.

    Raises
    ------
    ImportError
        ``enabled`` and tqdm is missing; the message names the extra.
    """
    if not enabled:
        return _Silent()
    try:
        from tqdm.auto import tqdm
    except ImportError as exc:
        raise ImportError("progress=True needs tqdm: pip install \"ancf-fmu[progress]\" "
                          "(or pip install tqdm)") from exc
    return tqdm(total=total, desc=desc, unit=unit, leave=False, dynamic_ncols=True)
