"""placements: the server's outcome may be pending (re-simulated off the request path)"""

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"


def upgrade():
    with op.batch_alter_table("placements", schema=None) as batch_op:
        batch_op.alter_column("server_legal", existing_type=sa.Boolean(), nullable=True)
        batch_op.alter_column("match", existing_type=sa.Boolean(), nullable=True)


def downgrade():
    with op.batch_alter_table("placements", schema=None) as batch_op:
        batch_op.alter_column("match", existing_type=sa.Boolean(), nullable=False)
        batch_op.alter_column("server_legal", existing_type=sa.Boolean(), nullable=False)
