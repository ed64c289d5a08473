"""Alembic's environment for the experiment store: run programmatically by
:func:`virtualtools.web.store.migrate`, on the connection it passes in."""

from alembic import context

from virtualtools.web.models import Base

connection = context.config.attributes["connection"]
context.configure(connection=connection, target_metadata=Base.metadata, render_as_batch=True)
with context.begin_transaction():
    context.run_migrations()
