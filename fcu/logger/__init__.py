"""PX4's ULog logger: :class:`fcu.logger.module.Logger` (module ``logger``), the ULog encoding
(:mod:`fcu.logger.ulog`), PX4 formats (:mod:`fcu.logger.formats`), profiles, file layout."""

from fcu.logger.files import list_logs, log_root
from fcu.logger.module import Logger

__all__ = ["Logger", "list_logs", "log_root"]
