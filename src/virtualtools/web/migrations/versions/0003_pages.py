"""pages: every page (tab, device, reload) that opened a session; which one sent each event; the active one"""

import sqlalchemy as sa
from alembic import op

revision = "0003"
down_revision = "0002"


def upgrade():
    op.create_table(
        "pages",
        sa.Column("id", sa.Integer(), autoincrement=True, nullable=False),
        sa.Column("session_id", sa.String(length=64), nullable=False),
        sa.Column("page", sa.String(length=32), nullable=False),
        sa.Column("opened_at", sa.Float(), nullable=False),
        sa.Column("resumed", sa.Boolean(), nullable=False),
        sa.ForeignKeyConstraint(["session_id"], ["sessions.id"], ondelete="CASCADE"),
        sa.PrimaryKeyConstraint("id"),
        sa.UniqueConstraint("page"),
    )
    op.create_index("ix_pages_session_id", "pages", ["session_id"])
    with op.batch_alter_table("events", schema=None) as batch_op:
        batch_op.add_column(sa.Column("page", sa.String(length=32), nullable=True))
    with op.batch_alter_table("sessions", schema=None) as batch_op:
        batch_op.add_column(sa.Column("active_page", sa.String(length=32), nullable=True))


def downgrade():
    op.drop_index("ix_pages_session_id", table_name="pages")
    op.drop_table("pages")
    with op.batch_alter_table("sessions", schema=None) as batch_op:
        batch_op.drop_column("active_page")
    with op.batch_alter_table("events", schema=None) as batch_op:
        batch_op.drop_column("page")
