"""ArrayChunk (service.proto: packed little-endian float64 or float32 values) to numpy."""

import numpy as np

from modalfold.v1 import service_pb2

_DTYPES = {service_pb2.PRECISION_UNSPECIFIED: np.dtype("<f8"),
           service_pb2.PRECISION_DOUBLE: np.dtype("<f8"),
           service_pb2.PRECISION_FLOAT: np.dtype("<f4")}


def chunk_values(chunk):
    """The chunk's values as float64 (float32 widened)."""
    dtype = _DTYPES.get(chunk.precision)
    if dtype is None:
        raise ValueError(f"ArrayChunk.precision: unknown value {chunk.precision}")
    if len(chunk.values) % dtype.itemsize:
        raise ValueError(f"ArrayChunk.values: {len(chunk.values)} bytes are not whole {dtype.name} values")
    return np.frombuffer(chunk.values, dtype=dtype).astype(np.float64)


def assemble_chunks(chunks):
    """One array from a stream of chunks, each placed at its offset; every value must arrive."""
    array, filled = None, 0
    for chunk in chunks:
        values = chunk_values(chunk)
        if array is None:
            array = np.empty(chunk.total, dtype=np.float64)
        if chunk.total != array.size or chunk.offset < 0 or chunk.offset + values.size > array.size:
            raise ValueError(f"ArrayChunk at offset {chunk.offset} ({values.size} values) overruns "
                             f"an array of {array.size}")
        array[chunk.offset:chunk.offset + values.size] = values
        filled += values.size
    if array is None:
        return np.empty(0, dtype=np.float64)
    if filled != array.size:
        raise ValueError(f"received {filled} of {array.size} values")
    return array


def positions_of(chunk):
    """A whole (n, 3) position array sent in one chunk."""
    return chunk_values(chunk).reshape(-1, 3)
