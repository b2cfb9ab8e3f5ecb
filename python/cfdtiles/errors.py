"""The one exception the package raises for bad datasets, bad bytes and bad arguments."""


class DatasetError(Exception):
    """A dataset that cannot be read, a tile that does not decode, or a request it cannot answer.

    The message names the file or URL and what is wrong."""
