"""Reads an ema-twin recording (.rrd) back into Python: the signals as one flat table, and the
event logs (faults, alarms, health) as text with their levels.

    pip install rerun-sdk==0.36.3
    python docs/read_recording.py run.rrd signals.csv

Prints the events and writes the signals to signals.csv (or prints a summary when no output is
given), with the columns `ema-twin run --csv` writes (time_s first, then the recorded signals in
the same names and units) and the values at full precision.

The file is read chunk by chunk (`rerun.experimental.RrdReader`), every row as logged. Rerun's
dataframe API (`rr.server.Server(...)` and `dataset.reader(index="sim_time")`, with the
`rerun-sdk[datafusion]` extra) also reads the signals, but keeps one row per time and entity:
two events logged at the same instant (an alarm and the one it implies) come back as one.
"""

import sys

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv
from rerun.experimental import RrdReader

SIGNALS = "/signals"
SIGNALS_COLUMN = "ema:signals"
EVENTS = {"/faults", "/alarms", "/health/verdict", "/health/detectors", "/health/class"}


def seconds(column):
    """A sim_time column (an Arrow duration in ns) as float seconds."""
    ns = pc.cast(column, pa.int64())
    return pc.divide(pc.cast(ns, pa.float64()), 1e9)


def read(path):
    """(signals, events) of the recording at `path`: a table with time_s and one column per
    signal, and a time-ordered list of (time_s, entity, level, text)."""
    batches, events = [], []
    for chunk in RrdReader(str(path)).stream():
        if chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        if chunk.entity_path == SIGNALS:
            batches.append(flatten(batch))
        elif chunk.entity_path in EVENTS:
            times = seconds(batch.column("sim_time")).to_pylist()
            levels = batch.column("TextLog:level").to_pylist()
            texts = batch.column("TextLog:text").to_pylist()
            for t, level, text in zip(times, levels, texts):
                events.append((t, chunk.entity_path, level[0], text[0]))
    signals = pa.Table.from_batches(batches).sort_by("time_s")
    # Stable: events of one instant keep the order they were logged in.
    events.sort(key=lambda e: e[0])
    return signals, events


def flatten(batch):
    """A signals chunk: one struct per row (in a one-element list) as one column per field."""
    rows = pc.list_flatten(batch.column(SIGNALS_COLUMN))
    columns = {"time_s": seconds(batch.column("sim_time"))}
    for k, field in enumerate(rows.type):
        columns[field.name] = pc.struct_field(rows, [k])
    return pa.RecordBatch.from_pydict(columns)


def main(argv):
    if len(argv) not in (2, 3):
        sys.exit(f"usage: {argv[0]} FILE.rrd [SIGNALS.csv]")
    signals, events = read(argv[1])
    for t, entity, level, text in events:
        print(f"{t:10.4f} s  {entity:18} {level:5}  {text}")
    if len(argv) == 3:
        pyarrow.csv.write_csv(signals, argv[2])
        print(f"{signals.num_rows} rows of {signals.num_columns} columns written to {argv[2]}")
    else:
        print(f"{signals.num_rows} rows; columns: {', '.join(signals.column_names)}")


if __name__ == "__main__":
    main(sys.argv)
