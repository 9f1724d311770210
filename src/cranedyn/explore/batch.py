"""Send the changes of one update to the page in a single message.

Bokeh's server sends one PATCH-DOC message per changed model property, and the page handles
each message as a task of its own: a run that changes the time histories, the girder's shape,
the time marker, the time slider and the readouts reached the page as nine messages, and the
plots the marker and the histories share were repainted once for the messages that arrived
before a frame and again for those after. The PATCH-DOC protocol takes a list of events,
which BokehJS applies in one task before one repaint; Bokeh itself never sends more than one.

:func:`one_message` holds the document's changes, lets Bokeh dispatch them as usual (model
callbacks run, and what they change joins the batch) while it catches the messages the
session would send, and sends their events as one message per connection. It reaches into
the session's connections, which are not public API; when they are not where it expects
them (another Bokeh version, or a document outside a server session, as in the tests) it
falls back to Bokeh's own hold and unhold, which sends the same events one by one.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Iterator
from contextlib import contextmanager

log = logging.getLogger(__name__)


def _session_of(doc):
    """The server session and its pending writes, or None when they are not reachable."""
    context = getattr(doc, "session_context", None)
    session = getattr(context, "_session", None)
    pending = getattr(session, "_pending_writes", None)
    connections = getattr(session, "_subscribed_connections", None)
    if pending is None or connections is None:
        return None
    if not all(hasattr(c, "send_patch_document") and hasattr(c, "_socket") for c in connections):
        return None
    return session


def _done() -> asyncio.Future:
    future = asyncio.get_running_loop().create_future()
    future.set_result(None)
    return future


@contextmanager
def one_message(doc) -> Iterator[None]:
    """Hold ``doc``'s changes and send them to each browser as one PATCH-DOC message.

    Must be used on the server's event loop with the document locked (a next-tick callback).
    """
    doc.hold("combine")
    try:
        yield
    finally:
        session = _session_of(doc)
        if session is None:
            doc.unhold()
        else:
            _send_batched(doc, session)


def _send_batched(doc, session) -> None:
    caught: dict[object, list] = {}
    connections = list(session._subscribed_connections)
    for connection in connections:
        events = caught.setdefault(connection, [])

        def catch(event, events=events):
            events.append(event)
            return _done()  # the session awaits what it would have written

        connection.send_patch_document = catch  # an instance attribute shadows the method
    try:
        doc.unhold()
    finally:
        for connection in connections:
            del connection.send_patch_document
    for connection, events in caught.items():
        if events:
            message = connection.protocol.create("PATCH-DOC", events)
            session._pending_writes.append(connection._socket.send_message(message))
